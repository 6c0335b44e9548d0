//! Stability under stress on a small grid: every cell ends finite with its energy budget closing
//! within `stress::ENERGY_BOUND`, or stops with a diagnosis; none runs past its step budget.

use super::common;
use coldspray::study::stress::{self, Grid};

#[test]
fn every_cell_closes_or_stops_cleanly() {
    let grid = Grid {
        speeds_m_per_s: vec![100.0, 1500.0],
        courants: vec![0.3, 0.9, 3.0],
        resolutions: vec![8],
        end_times_s: vec![150e-9],
        max_steps: 20_000,
    };
    let plan_for = |v: f64, c: f64, n: u32, t: f64| {
        common::plan(
            "studies/cu-steel-700.toml",
            &[
                &format!("particle.velocity_m_per_s={v}"),
                &format!("time.courant={c}"),
                &format!("resolution.particles_per_diameter={n}"),
                &format!("time.end_time_s={t}"),
                "output.snapshot_interval_s=1.5e-7",
                "output.history_interval_s=1.5e-7",
            ],
        )
    };
    let cells = stress::run(&grid, &plan_for);
    for c in &cells {
        eprintln!(
            "{} m/s C={}: {} {:.2e} {:?}",
            c.speed_m_per_s, c.courant, c.status, c.energy_error_over_initial_kinetic, c.diagnosis
        );
        match c.status {
            stress::Status::Finished => {
                assert!(c.all_finite, "{c:?}");
                assert!(c.energy_closes, "finished with an open energy budget: {c:?}");
            }
            _ => assert!(c.diagnosis.as_ref().is_some_and(|d| d.contains("step")), "{c:?}"),
        }
        assert!(c.steps <= grid.max_steps);
    }
    assert!(cells.iter().any(|c| c.status == stress::Status::Stopped), "Courant 3 must stop some cell");
}
