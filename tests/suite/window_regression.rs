//! CI regression on the predicted deposition window. `reports/<study>/window.json` records v_cr
//! and v_max at the study's own (CI) resolution; this test recomputes them and fails, naming both
//! values, when an end moves by more than the tolerance or appears/disappears.
//!
//! Tolerance: each end is a bisection midpoint known to ± `tolerance_m_per_s` (5 m/s), so two
//! searches that bracket the same change of outcome differently can differ by up to twice that;
//! a margin of 10 m/s is added for changes that move the outcome at one bisection point without
//! being physical news. The same code reproduces the recorded numbers exactly (runs are
//! deterministic); no convergence study exists yet to justify a tighter or looser bound.

use super::common;
use coldspray::scene::{Study, materials};
use coldspray::study::window;

const MARGIN_M_PER_S: f64 = 10.0;

fn check(study: &str) {
    let recorded: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(common::root(&format!("reports/{study}/window.json"))).unwrap())
            .unwrap();
    let s = Study::load(&common::root(&format!("studies/{study}.toml")), &[], &materials::default_data_dir()).unwrap();
    let w = window::run(&s, &|_| {}).unwrap();
    let tol = 2.0 * w.tolerance_m_per_s + MARGIN_M_PER_S;
    for (key, now) in [("v_cr_m_per_s", w.v_cr_m_per_s), ("v_max_m_per_s", w.v_max_m_per_s)] {
        let before = recorded[key].as_f64();
        match (before, now) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                assert!((a - b).abs() <= tol, "{study}: {key} moved from {a} to {b} m/s (tolerance {tol} m/s)")
            }
            (a, b) => panic!("{study}: {key} changed from {a:?} to {b:?}"),
        }
    }
}

#[test]
fn seed_window_has_not_moved() {
    check("al-steel-window");
}

#[test]
fn strong_adhesion_window_has_not_moved() {
    check("al-steel-window-strong-adhesion");
}

/// The window at the calibrated cohesive zone (studies/al-steel-window-calibrated.toml).
#[test]
fn calibrated_window_has_not_moved() {
    check("al-steel-window-calibrated");
}
