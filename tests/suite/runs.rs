//! Runs: Case A smoke, determinism across thread counts, divergence diagnosis, study smoke and the
//! CLI's outputs.

use super::common;
use coldspray::output;
use coldspray::sph::{Simulation, SimulationError, diagnostics};
use coldspray::study::observables;

const CASE_A: &str = "studies/cu-steel-700.toml";

/// Case A at a coarse resolution (10 cells across the particle) for 400 steps: every field stays
/// finite and the particle flattens (wider than tall, wider than its diameter).
#[test]
fn case_a_coarse_runs_and_flattens() {
    let plan = common::plan(CASE_A, &["resolution.particles_per_diameter=10"]);
    let sim = common::run_steps(plan, 400);
    let st = &sim.particles.state;
    assert!(st.x.iter().all(|x| x.x.is_finite() && x.y.is_finite()));
    assert!(st.rho.iter().chain(&st.e).chain(&sim.particles.p).all(|v| v.is_finite()));
    let o = observables::impact(&sim);
    eprintln!("Case A coarse after {} steps ({:.1} ns): {o:?}", sim.step, sim.time_s * 1e9);
    assert!(o.particle_width_over_diameter > 1.2, "width ratio {}", o.particle_width_over_diameter);
    assert!(o.particle_height_over_diameter < 0.85, "height ratio {}", o.particle_height_over_diameter);
    assert!(o.crater_depth_m > 0.0);
    assert!(diagnostics::max_plastic_strain(&sim) > 0.5);
    assert!(diagnostics::max_temperature(&sim).unwrap() > 350.0);
}

fn summary_numbers(threads: usize) -> serde_json::Value {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let plan = common::plan(CASE_A, &["resolution.particles_per_diameter=10"]);
        let mut sim = Simulation::new(plan);
        let e0 = diagnostics::energy(&sim);
        while sim.step < 150 {
            sim.step().unwrap();
        }
        let mut v = serde_json::to_value(output::summary(&sim, &e0, 0.0, None)).unwrap();
        let obj = v.as_object_mut().unwrap();
        obj.remove("wall_time_s");
        obj.remove("threads");
        v
    })
}

/// The same run at 1 and 2 threads gives bit-identical summary numbers (JSON prints f64 exactly).
#[test]
fn results_are_identical_at_one_and_two_threads() {
    let one = summary_numbers(1);
    let two = summary_numbers(2);
    assert_eq!(one, two);
}

/// A far too large Courant number makes the run blow up: it stops with a diagnosis naming the
/// step, the particle, its body and the quantity, instead of running on with NaNs. The energy
/// drift guard (which would stop it earlier, see below) is lifted here to reach that diagnosis.
#[test]
fn diverging_run_stops_with_a_diagnosis() {
    let plan =
        common::plan(CASE_A, &["resolution.particles_per_diameter=8", "time.courant=8", "time.max_energy_drift=1e3"]);
    let mut sim = Simulation::new(plan);
    let err = loop {
        match sim.step() {
            Ok(()) => assert!(sim.step < 2000, "the run should have diverged"),
            Err(e) => break e,
        }
    };
    match &err {
        SimulationError::Diverged { step, particle, body, quantity, .. } => {
            assert!(*step > 0 && *particle < sim.particles.len());
            assert!(body == "particle" || body == "substrate");
            assert!(!quantity.is_empty());
        }
        // The invariants now catch such a run before its state turns non-finite; their
        // diagnosis names the step and the broken quantity.
        SimulationError::Invariant { step, invariant, .. } => {
            assert!(*step > 0 && !invariant.is_empty());
        }
        other => panic!("expected a divergence diagnosis, got {other}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("step") && (msg.contains("particle") || msg.contains("invariant")), "{msg}");

    // With the default guard the same run stops earlier, on its energy budget.
    let mut sim = Simulation::new(common::plan(CASE_A, &["resolution.particles_per_diameter=8", "time.courant=8"]));
    let err = loop {
        if let Err(e) = sim.step() {
            break e;
        }
    };
    assert!(
        matches!(
            err,
            SimulationError::EnergyDrift { .. } | SimulationError::Diverged { .. } | SimulationError::Invariant { .. }
        ),
        "{err}"
    );
}

/// Every study file runs a few steps.
#[test]
fn every_study_runs_a_few_steps() {
    for entry in std::fs::read_dir(common::root("studies")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let rel = format!("studies/{}", path.file_name().unwrap().to_str().unwrap());
            let sim = common::run_steps(common::plan(&rel, &[]), 3);
            assert_eq!(sim.step, 3, "{rel}");
        }
    }
}

/// The CLI writes summary.json, history.csv and VTK snapshots; refuses a non-empty folder
/// without --force; and reports bad input with exit code 2.
#[test]
fn cli_run_writes_outputs_and_protects_folders() {
    let exe = env!("CARGO_BIN_EXE_coldspray");
    let dir = std::env::temp_dir().join(format!("coldspray-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let args = |extra: &[&str]| {
        let mut a = vec![
            "run".to_string(),
            common::root(CASE_A).to_str().unwrap().to_string(),
            "--set".into(),
            "resolution.particles_per_diameter=8".into(),
            "--set".into(),
            "time.end_time_s=4e-9".into(),
            "--set".into(),
            "output.snapshot_interval_s=2e-9".into(),
            "--out".into(),
            dir.to_str().unwrap().to_string(),
            "--quiet".into(),
        ];
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let status = std::process::Command::new(exe).args(args(&[])).status().unwrap();
    assert!(status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for key in [
        "particles",
        "steps",
        "end_time_s",
        "wall_time_s",
        "threads",
        "energy",
        "momentum_kg_m_per_s",
        "max_temperature_k",
        "max_plastic_strain",
        "plan",
        "passes",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    for key in
        ["kinetic_j_per_m", "internal_j_per_m", "plastic_work_j_per_m", "viscous_dissipation_j_per_m", "total_j_per_m"]
    {
        assert!(summary["energy"].get(key).is_some(), "energy lacks {key}");
    }
    assert!((summary["end_time_s"].as_f64().unwrap() - 4e-9).abs() < 1e-15);
    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    assert!(history.starts_with("time_s,step,dt_s,kinetic_energy_j_per_m"));
    assert_eq!(history.lines().count(), 1 + 5, "rows at 0, 1, 2, 3, 4 ns");
    let pvd = std::fs::read_to_string(dir.join("snapshots.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 3, "snapshots at 0, 2, 4 ns");
    let vtu = std::fs::read_to_string(dir.join("snapshots/snapshot_0002.vtu")).unwrap();
    for field in [
        "velocity_m_per_s",
        "density_kg_per_m3",
        "pressure_pa",
        "von_mises_pa",
        "plastic_strain",
        "temperature_k",
        "body_id",
    ] {
        assert!(vtu.contains(&format!("Name=\"{field}\"")), "snapshot lacks {field}");
    }
    // A second run into the same folder is refused and leaves the results alone.
    let out = std::process::Command::new(exe).args(args(&[])).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert!(dir.join("summary.json").exists());
    let status = std::process::Command::new(exe).args(args(&["--force"])).status().unwrap();
    assert!(status.success());
    // Bad input: exit code 2 and a message naming the field.
    let out = std::process::Command::new(exe).args(args(&["--force", "--set", "time.courant=-1"])).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("time.courant"));
    let _ = std::fs::remove_dir_all(&dir);
}
