//! A window search with a zero tolerance never ended (fixed in the parameter
//! table). The bisection runs while the bracket is wider than twice the tolerance; at zero the two
//! ends converge to adjacent floating-point numbers whose midpoint is one of them, and the loop
//! ran simulations forever. `window.tolerance_m_per_s` now has a lower bound of 0.01 m/s, and a
//! scene below it is refused before anything runs, naming the field and the range.

use coldspray::scene::{Study, materials};

#[test]
fn a_zero_window_tolerance_is_refused() {
    let path = super::super::common::root("studies/al-steel-window.toml");
    for bad in ["0", "0.0", "-5", "0.001"] {
        let err = Study::load(&path, &[format!("window.tolerance_m_per_s={bad}")], &materials::default_data_dir())
            .expect_err("a tolerance below 0.01 m/s must be refused")
            .to_string();
        assert!(err.contains("window.tolerance_m_per_s") && err.contains("[1e-2"), "{err}");
    }
}
