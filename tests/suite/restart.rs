//! Checkpoint and restart: a run paused and continued is the run that never stopped, bit for
//! bit (history, summary but its wall time, snapshots), at another thread count too; a
//! checkpoint of another plan or a damaged file is refused with a message, never a panic.

use super::common;
use coldspray::sph::Simulation;
use coldspray::sph::checkpoint::{self, Checkpoint};
use std::path::{Path, PathBuf};
use std::process::Command;

const GATED: &str = "studies/al-steel-window-gated.toml";
const CASE_A_RZ: &str = "studies/cu-steel-700-rz.toml";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("coldspray-restart-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// `coldspray run` on the gated study at 8 cells and 900 m/s to 150 ns: the particle lands,
/// bonds form, activate and break, so every part of the state is exercised.
fn run(extra: &[&str]) -> std::process::Output {
    let mut args: Vec<String> = vec!["run".into(), common::root(GATED).to_str().unwrap().into(), "--quiet".into()];
    for s in [
        "resolution.particles_per_diameter=8",
        "particle.velocity_m_per_s=900",
        "time.end_time_s=1.5e-7",
        "output.history_interval_s=2e-9",
        "output.snapshot_interval_s=2e-8",
    ] {
        args.push("--set".into());
        args.push(s.into());
    }
    args.extend(extra.iter().map(|s| s.to_string()));
    Command::new(env!("CARGO_BIN_EXE_coldspray")).args(args).output().unwrap()
}

fn summary_without_wall_time(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("wall_time_s");
    v.as_object_mut().unwrap().remove("threads");
    v
}

#[test]
fn paused_and_restarted_run_is_bit_identical_to_one_that_never_stopped() {
    let (full, part) = (scratch("full"), scratch("part"));
    assert!(run(&["--out", full.to_str().unwrap()]).status.success());
    let paused = run(&["--out", part.to_str().unwrap(), "--pause-at", "9e-8", "--checkpoint-every", "3e-8"]);
    assert!(paused.status.success(), "{}", String::from_utf8_lossy(&paused.stderr));
    assert!(part.join("checkpoint.bin").exists());
    assert!(!part.join("summary.json").exists(), "a paused run writes no summary");
    // Continued on one thread where the first part ran on all: results do not depend on it.
    let resumed = run(&["--restart", part.to_str().unwrap(), "--threads", "1"]);
    assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stderr));
    let summary = summary_without_wall_time(&full);
    assert!(summary["bonds"]["formed"].as_u64().unwrap() > 0, "the run must exercise bonds: {}", summary["bonds"]);
    assert!(summary["steps"].as_u64().unwrap() > 600);
    assert_eq!(std::fs::read(full.join("history.csv")).unwrap(), std::fs::read(part.join("history.csv")).unwrap());
    assert_eq!(summary, summary_without_wall_time(&part));
    let names: Vec<_> = std::fs::read_dir(full.join("snapshots")).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(names.len() >= 8);
    for name in names {
        let a = std::fs::read(full.join("snapshots").join(&name)).unwrap();
        let b = std::fs::read(part.join("snapshots").join(&name)).unwrap();
        assert!(a == b, "snapshot {name:?} differs");
    }

    // The same checkpoint onto another plan is refused, naming the file; so is a damaged one.
    let other = run(&["--restart", part.to_str().unwrap(), "--set", "particle.velocity_m_per_s=800"]);
    assert_eq!(other.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&other.stderr);
    assert!(msg.contains("checkpoint.bin") && msg.contains("another plan"), "{msg}");
    let bytes = std::fs::read(part.join("checkpoint.bin")).unwrap();
    std::fs::write(part.join("checkpoint.bin"), &bytes[..bytes.len() / 2]).unwrap();
    let damaged = run(&["--restart", part.to_str().unwrap()]);
    assert_eq!(damaged.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&damaged.stderr).contains("unreadable checkpoint"));
    let _ = std::fs::remove_dir_all(&full);
    let _ = std::fs::remove_dir_all(&part);
}

/// In RZ (mirror pair lists, ring masses, the axis guard) a simulation restored from its encoded
/// checkpoint takes the same steps as the one it was taken from, under either integrator (the
/// leapfrog carries its last rates in the checkpoint).
#[test]
fn axisymmetric_simulation_continues_identically_from_its_checkpoint() {
    for integrator in ["midpoint", "leapfrog"] {
        continues_identically(integrator);
    }
}

fn continues_identically(integrator: &str) {
    let set = format!("time.integrator=\"{integrator}\"");
    let plan = common::plan(CASE_A_RZ, &["resolution.particles_per_diameter=8", &set]);
    let mut a = Simulation::new(plan.clone());
    a.coast(a.free_flight_time());
    for _ in 0..150 {
        a.step().unwrap();
    }
    let path = Path::new("in-memory");
    let kept: Checkpoint = checkpoint::decode(&checkpoint::encode(&Checkpoint::of(&a)), path).unwrap();
    assert_eq!(kept, Checkpoint::of(&a));
    let mut b = kept.restore(plan, path).unwrap();
    for _ in 0..150 {
        a.step().unwrap();
        b.step().unwrap();
    }
    assert_eq!(a.particles.state, b.particles.state);
    assert_eq!(a.time_s.to_bits(), b.time_s.to_bits());
    assert_eq!(a.ledger, b.ledger);
    assert_eq!(a.counters, b.counters);
}
