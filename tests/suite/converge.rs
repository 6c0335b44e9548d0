//! The convergence estimate: observed order and Richardson extrapolation recover a known power
//! law exactly, with equal and unequal refinement ratios; oscillation gives no estimate.

use coldspray::study::converge::richardson;

#[test]
fn richardson_recovers_a_power_law() {
    for (n, p_true) in [([10.0, 20.0, 40.0], 2.0), ([10.0, 14.0, 20.0], 1.3), ([12.0, 20.0, 28.0], 0.8)] {
        let f = |n: f64| 1.75 + 3.0 * n.powf(-p_true);
        let (p, est, note) = richardson(n, [f(n[0]), f(n[1]), f(n[2])]);
        assert!((p.unwrap() - p_true).abs() < 1e-8, "{n:?}: order {p:?} {note}");
        assert!((est.unwrap() - 1.75).abs() < 1e-8, "{n:?}: estimate {est:?}");
    }
    // |differences| 0.2 then 0.1 at ratio 2: order 1 from the magnitudes, estimate 1.1 − 0.1.
    let (p, est, note) = richardson([10.0, 20.0, 40.0], [1.0, 1.2, 1.1]);
    assert!((p.unwrap() - 1.0).abs() < 1e-9 && (est.unwrap() - 1.0).abs() < 1e-9, "{p:?} {est:?}");
    assert!(note.contains("oscillatory"), "{note}");
    let (p, est, _) = richardson([10.0, 20.0, 40.0], [1.0, 1.1, 0.9]);
    assert!(p.is_none() && est.is_none());
}
