//! A log-space calibration parameter left its box by one ulp (fixed in
//! `calibrate::Parameter::value`). The map u ∈ [0, 1] → exp(ln min + u (ln max − ln min)) gives
//! exp(ln min) at u = 0, which for many values lies one ulp below min (1e3 → 999.9999999999998,
//! 3e7 → 29999999.999999948): the point then failed the parameter table's range check and the
//! calibration stopped with a range error on its own lower bound. The value is now clamped to
//! [min, max] after the map.

use coldspray::calibrate::Parameter;

#[test]
fn log_space_ends_are_the_bounds_exactly() {
    for (min, max) in [(1e3_f64, 1e10_f64), (3e7, 1e8), (5e7, 2e8), (1e-8, 1e-5)] {
        // The round trip that misses: the bug's precondition holds for these bounds.
        assert!(min.ln().exp() < min, "{min}: exp(ln min) no longer falls below min; pick another bound");
        let p = Parameter { path: "contact.cohesive_zone.sigma0_pa".into(), min, max, log: true, start: min };
        assert_eq!(p.value(0.0), min, "u = 0 must give min exactly");
        for u in [-0.5, 0.0, 0.3, 1.0, 1.7] {
            let v = p.value(u);
            assert!(v >= min && v <= max, "u = {u}: {v} outside [{min}, {max}]");
        }
    }
}
