//! The two time integrators (`integrate`): the leapfrog is second order in time like the midpoint
//! rule, keeps the invariants on Case A, gives the same results at any thread count, is not
//! disturbed by a diagnostic evaluation, and judges a bonded impact as the midpoint rule does.

use super::common;
use coldspray::scene::geometry;
use coldspray::scene::{Study, materials};
use coldspray::sph::Simulation;
use coldspray::sph::plan::{BodyPlan, Geometry, Integrator};
use coldspray::sph::tensor::Vec2;
use coldspray::study::impact;

use coldspray::study::observables;

const CASE_A: &str = "studies/cu-steel-700.toml";

/// A free elastic aluminium block (20 × 20 particles, no artificial viscosity: every rate is a
/// smooth function of the state) started with a smooth velocity field, v = u0 (sin(πx/L),
/// −sin(πy/L)), run for two transits of a longitudinal wave across it; returns the velocity of
/// every particle at the end (m/s).
fn ringing_block(integrator: Integrator, courant: f64) -> Vec<Vec2> {
    let material = common::material("al_pure", true);
    let c_l = material.longitudinal_wave_speed();
    let (dp, n) = (1e-6, 20usize);
    let width = n as f64 * dp;
    let lattice = geometry::rectangle(Vec2::new(-0.5 * width, -0.5 * width), n, n, dp, 0);
    let body = BodyPlan::new("block", material, dp, lattice, Vec2::zeros(), 293.0);
    let t_end = 2.0 * width / c_l;
    let mut plan = common::single_body_plan("ringing", Geometry::PlaneStrain, body, 1.3 * dp, t_end);
    plan.artificial_viscosity = None;
    plan.time.courant = courant;
    plan.time.integrator = integrator;
    let mut sim = Simulation::new(plan);
    let u0 = 1.0;
    let k = std::f64::consts::PI / width;
    for (x, v) in sim.particles.state.x.iter().zip(sim.particles.state.v.iter_mut()) {
        *v = Vec2::new(u0 * (k * x.x).sin(), -u0 * (k * x.y).sin());
    }
    sim.run(|_| {}).unwrap_or_else(|e| panic!("{integrator:?} at C = {courant}: {e}"));
    sim.particles.state.v
}

/// Root-mean-square difference of two velocity fields (m/s).
fn rms_difference(a: &[Vec2], b: &[Vec2]) -> f64 {
    (a.iter().zip(b).map(|(a, b)| (a - b).norm_squared()).sum::<f64>() / a.len() as f64).sqrt()
}

#[test]
fn both_integrators_are_second_order_in_time() {
    for integrator in [Integrator::Midpoint, Integrator::Leapfrog] {
        let runs: Vec<Vec<Vec2>> = [0.075, 0.0375, 0.01875].iter().map(|&c| ringing_block(integrator, c)).collect();
        let (d1, d2) = (rms_difference(&runs[0], &runs[1]), rms_difference(&runs[1], &runs[2]));
        let order = (d1 / d2).log2();
        eprintln!("{integrator:?}: velocity field changes by {d1:.3e} and {d2:.3e} m/s (order {order:.2})");
        // Second order: the differences fall by 4 per halving of Δt (measured: 2.03 midpoint,
        // 2.27 leapfrog). At C = 0.15 → 0.075 both read higher orders (2.35 and 2.91): the
        // inviscid grid-scale modes still grow there (see the module header of `integrate`).
        assert!(
            (1.7..2.5).contains(&order),
            "{integrator:?}: the velocity field converges at order {order:.2} in time"
        );
    }
}

/// Case A at 10 cells to 120 ns (contact, jetting, rebound of the substrate's surface) with the
/// leapfrog: every invariant holds and the shapes are those of the midpoint rule to well within
/// the spatial error (the time error of both is ~1e-3 at C = 0.3, measured against the midpoint
/// rule at C = 0.075).
#[test]
fn leapfrog_keeps_the_invariants_on_case_a_and_agrees_with_the_midpoint_rule() {
    let at = |integrator: &str| {
        let plan = common::plan(
            CASE_A,
            &[
                "resolution.particles_per_diameter=10",
                "time.end_time_s=1.2e-7",
                &format!("time.integrator=\"{integrator}\""),
            ],
        );
        let mut sim = Simulation::new(plan);
        sim.coast(sim.free_flight_time());
        sim.run(|_| {}).unwrap_or_else(|e| panic!("{integrator}: {e}"));
        sim
    };
    let (mid, leap) = (at("midpoint"), at("leapfrog"));
    let inv = leap.invariants;
    eprintln!("leapfrog invariants {inv:?}; steps {} (midpoint {})", leap.step, mid.step);
    assert!(inv.min_internal_energy_over_initial_specific_kinetic >= -1e-3);
    assert!(inv.max_kinetic_energy_over_initial <= 1.0 + 1e-3);
    assert!(inv.max_dissipation_over_supplied <= 1.0 + 1e-2);
    assert!(inv.min_contact_energy_j_per_m >= 0.0);
    let (a, b) = (observables::impact(&mid), observables::impact(&leap));
    for (name, x, y) in [
        ("flattening", a.flattening_ratio, b.flattening_ratio),
        ("height", a.height_ratio, b.height_ratio),
        ("crater depth", a.crater_depth_m, b.crater_depth_m),
    ] {
        let rel = (x - y).abs() / x.abs();
        eprintln!("{name}: midpoint {x:.5e}, leapfrog {y:.5e} ({rel:.1e})");
        assert!(rel < 1e-2, "{name}: midpoint {x}, leapfrog {y}");
    }
    // One evaluation per step (and one before the first), against two.
    let evaluations = |s: &Simulation| s.counters.passes["momentum_energy"];
    assert_eq!(evaluations(&leap), leap.step + 1);
    assert_eq!(evaluations(&mid), 2 * mid.step);
}

/// A diagnostic evaluation of the rates between steps leaves the leapfrog's next steps as they
/// were (it carries its rates from one step to the next).
#[test]
fn a_diagnostic_evaluation_does_not_disturb_the_leapfrog() {
    let plan = common::plan(
        CASE_A,
        &["resolution.particles_per_diameter=8", "time.integrator=\"leapfrog\"", "time.end_time_s=1e-6"],
    );
    let mut a = Simulation::new(plan.clone());
    a.coast(a.free_flight_time());
    let mut b = a.clone();
    for k in 0..200 {
        a.step().unwrap();
        b.step().unwrap();
        if k % 50 == 0 {
            let _ = b.rates_now();
        }
    }
    assert_eq!(a.particles.state, b.particles.state);
    assert_eq!(a.ledger, b.ledger);
}

/// With a cohesive zone the leapfrog's bonds carry the law's traction at each evaluation (no
/// secant stage), form before it and commit after the last kick. The calibrated sphere at 14
/// cells and 480 m/s (RZ, impulse-gated bonds), judged by both integrators, the leapfrog at
/// C = 0.2 (below its stability limit on this scene: at 0.25 it breaks the internal-energy
/// invariant at 20 cells), the midpoint rule at its default 0.3: both deposit, with bonds intact
/// at the decision, and the separation budget agrees within 3 % (measured: adhesion energy 0.2 %,
/// rebound energy 0.3 % apart; the leapfrog at C = 0.15 lies 1.9 % from the midpoint rule's
/// rebound energy, so 3 % is the time-step error of either, not the bonds').
#[test]
fn leapfrog_with_a_cohesive_zone_judges_as_the_midpoint_rule() {
    let scene = common::root("studies/al-steel-window-balsara-rz-calibrated.toml");
    let judge = |integrator: &str, courant: &str| {
        let overrides = [
            "resolution.particles_per_diameter=14".to_string(),
            format!("time.integrator=\"{integrator}\""),
            format!("time.courant={courant}"),
        ];
        let study = Study::load(&scene, &overrides, &materials::default_data_dir()).unwrap();
        impact::run(study.plan_at_speed(480.0).unwrap(), &study.criteria)
            .unwrap_or_else(|e| panic!("{integrator} at C = {courant}: {e}"))
    };
    let (mid, leap) = (judge("midpoint", "0.3"), judge("leapfrog", "0.2"));
    assert_eq!(leap.outcome.name(), mid.outcome.name());
    assert_eq!(mid.outcome.name(), "deposited");
    let (bm, bl) = (mid.separation.expect("a budget"), leap.separation.expect("a budget"));
    assert!(bl.intact_bonds > 0, "the leapfrog's deposit is held by bonds");
    for (name, a, b) in [
        ("adhesion energy", bl.adhesion_energy_j_per_m, bm.adhesion_energy_j_per_m),
        ("rebound energy", bl.rebound_energy_j_per_m, bm.rebound_energy_j_per_m),
    ] {
        assert!((a - b).abs() <= 0.03 * b, "{name}: leapfrog {a:e} against midpoint {b:e}");
    }
}
