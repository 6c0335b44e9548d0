//! Bisection of the outcome over one scene value (`study::bisect`, `coldspray bisect`): the
//! bracketing logic on synthetic outcomes, bad input refused before any run, and one real
//! bisection of the activation threshold whose bracket ends are judged with different outcomes
//! and whose runs are those of the study variant at each value.

use super::common;
use coldspray::scene::{Study, materials};
use coldspray::study::bisect::{self, Settings};
use coldspray::study::impact::{self, ImpactResult, Outcome};

const CALIBRATED: &str = "studies/al-steel-window-balsara-rz-calibrated.toml";
const THRESHOLD: &str = "contact.cohesive_zone.activation.threshold";

fn settings(from: f64, to: f64, tolerance: f64, per_round: usize) -> Settings {
    Settings { parameter: THRESHOLD.into(), speed_m_per_s: 480.0, from, to, tolerance, per_round }
}

/// Synthetic outcomes: deposited where `deposits(value)`.
fn outcomes(deposits: impl Fn(f64) -> bool) -> impl Fn(&[f64]) -> Result<Vec<ImpactResult>, ()> {
    move |values: &[f64]| {
        Ok(values.iter().map(|&v| common::judged(480.0, if deposits(v) { 0.0 } else { 2.0 })).collect())
    }
}

/// A single change at 17.3: the bracket holds it, is at most 2 × tolerance wide, and its midpoint
/// is the value; bisection takes 2 + ⌈log2(20 / 0.5)⌉ = 8 runs, three points a round (each round
/// a quarter of the bracket) 2 + 3 ⌈log4(40)⌉ = 11.
#[test]
fn bisection_brackets_a_single_change_within_the_tolerance() {
    for (per_round, runs) in [(1, 8), (3, 11)] {
        let s = settings(10.0, 30.0, 0.25, per_round);
        let b = bisect::search(&s, &outcomes(|v| v < 17.3)).unwrap();
        let (lo, hi) = b.bracket.unwrap();
        assert!(lo < 17.3 && 17.3 <= hi, "bracket {lo}–{hi}");
        assert!(hi - lo <= 0.5, "bracket {lo}–{hi}");
        assert_eq!(b.value, Some(0.5 * (lo + hi)));
        assert_eq!(b.outcome_below, Some(Outcome::Deposited));
        assert_eq!(b.evaluations.len(), runs, "per round {per_round}");
        assert!(b.evaluations.windows(2).all(|p| p[0].value < p[1].value), "sorted, no value twice");
        assert!(b.notes.is_empty(), "{:?}", b.notes);
    }
}

/// Both ends with the same outcome: no value, and a note that says so; nothing else is run.
#[test]
fn bisection_without_a_change_in_the_range_reports_none() {
    let b = bisect::search(&settings(10.0, 30.0, 0.25, 1), &outcomes(|_| true)).unwrap();
    assert_eq!((b.value, b.bracket), (None, None));
    assert_eq!(b.evaluations.len(), 2);
    assert!(b.notes[0].contains("widen the range"), "{:?}", b.notes);
}

/// Outcomes that change three times among the points of one round: the first change from below
/// is kept, and the notes say the outcome is not monotone there.
#[test]
fn bisection_keeps_the_first_change_and_names_a_non_monotone_outcome() {
    let deposits = |v: f64| v < 17.3 || (22.0..26.0).contains(&v);
    let b = bisect::search(&settings(10.0, 30.0, 0.25, 3), &outcomes(deposits)).unwrap();
    let (lo, hi) = b.bracket.unwrap();
    assert!(lo < 17.3 && 17.3 <= hi, "bracket {lo}–{hi}");
    assert!(b.notes.iter().any(|n| n.contains("not monotone")), "{:?}", b.notes);
}

/// Bad settings stop before any run, with an error naming the scene file and the parameter.
#[test]
fn bisection_refuses_bad_settings_naming_the_field() {
    let study = Study::load(&common::root(CALIBRATED), &[], &materials::default_data_dir()).unwrap();
    let cases = [
        (settings(30.0, 10.0, 0.25, 1), "from < to"),
        (settings(10.0, 30.0, 0.0, 1), "tolerance"),
        (settings(10.0, 30.0, 0.25, 0), "points per round"),
        (settings(-1.0, 30.0, 0.25, 1), "allowed range"),
        (
            Settings { parameter: "contact.cohesive_zone.nonsense".into(), ..settings(10.0, 30.0, 0.25, 1) },
            "not a scene value",
        ),
    ];
    for (s, says) in cases {
        let e = s.check(&study).expect_err(says).to_string();
        assert!(e.contains(&s.parameter) && e.contains(says) && e.contains("calibrated.toml"), "{e}");
    }
}

/// `coldspray bisect` on the calibrated sphere at 10 cells and 480 m/s over the contact-impulse
/// threshold 5–40 Pa·s (tolerance 2.5): the ends of the final bracket are judged with different
/// outcomes (deposited at the lower threshold), the bracket is at most 5 Pa·s wide, the value is
/// its midpoint, evaluations.csv holds every run with the value in its first column, and a run
/// of the study variant at one of the values, judged here, is that row's run exactly (outcome,
/// steps and rebound distance): the value reached the runs. Bad input exits with code 2.
#[test]
fn cli_bisect_writes_a_bracket_judged_on_both_sides() {
    let exe = env!("CARGO_BIN_EXE_coldspray");
    let dir = std::env::temp_dir().join(format!("coldspray-bisect-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let scene = common::root(CALIBRATED);
    let args = |from: &str, to: &str| {
        let mut a: Vec<String> = ["bisect", scene.to_str().unwrap(), "--set", "resolution.particles_per_diameter=10"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        for (k, v) in [("--parameter", THRESHOLD), ("--speed", "480"), ("--from", from), ("--to", to)] {
            a.extend([k.to_string(), v.to_string()]);
        }
        a.extend(["--tolerance", "2.5", "--out", dir.to_str().unwrap(), "--force", "--quiet"].map(String::from));
        a
    };
    let out = std::process::Command::new(exe).args(args("5", "40")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("bisect.json")).unwrap()).unwrap();
    let (lo, hi) = (file["bracket"][0].as_f64().unwrap(), file["bracket"][1].as_f64().unwrap());
    assert!(hi - lo <= 5.0, "bracket {lo}–{hi}");
    assert_eq!(file["value"].as_f64(), Some(0.5 * (lo + hi)));
    let evaluations = file["evaluations"].as_array().unwrap();
    let outcome_at = |v: f64| {
        let p = evaluations.iter().find(|p| p["value"].as_f64() == Some(v)).expect("bracket ends are runs");
        p["result"]["outcome"].as_str().unwrap().to_string()
    };
    assert_eq!(outcome_at(lo), "deposited");
    assert_ne!(outcome_at(hi), "deposited");
    let csv = std::fs::read_to_string(dir.join("evaluations.csv")).unwrap();
    assert!(csv.starts_with(&format!("{THRESHOLD},speed_m_per_s,outcome")), "{}", &csv[..80]);
    assert_eq!(csv.lines().count(), 1 + evaluations.len());
    // The run at the bracket's upper end, judged here from the study variant.
    let study = Study::load(&scene, &["resolution.particles_per_diameter=10".into()], &materials::default_data_dir())
        .unwrap()
        .with(&[(THRESHOLD, hi)])
        .unwrap();
    let here = impact::run(study.plan_at_speed(480.0).unwrap(), &study.criteria).unwrap();
    let there = &evaluations.iter().find(|p| p["value"].as_f64() == Some(hi)).unwrap()["result"];
    assert_eq!(here.outcome.name(), there["outcome"].as_str().unwrap());
    assert_eq!(here.steps, there["steps"].as_u64().unwrap());
    assert_eq!(here.rebound_distance_m, there["rebound_distance_m"].as_f64().unwrap());
    let bad = std::process::Command::new(exe).args(args("40", "5")).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let message = String::from_utf8_lossy(&bad.stderr);
    assert!(message.contains(THRESHOLD) && message.contains("from < to"), "{message}");
    let _ = std::fs::remove_dir_all(&dir);
}
