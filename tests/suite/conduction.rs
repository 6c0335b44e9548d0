//! Heat conduction against the 1D error-function solution.
//!
//! A copper block at rest, left half at T1 and right half at T2: with no motion, only the
//! conduction pass changes anything and T(x, t) = (T1 + T2)/2 − (T1 − T2)/2 · erf(x / (2√(α t))),
//! α = k/(ρ c_p), until the diffusion front reaches the ends (the block is long enough that it
//! does not). Also checks that heat is conserved: Σ m c_p T stays constant, and that e follows T
//! (one thermal state): each particle's e changes by c_p ΔT. The Grüneisen parameter is set to 0
//! so that the heat moved into e does not set the block in motion through its thermal pressure
//! (a 100 K step in a constrained copper block is ~0.7 GPa), which would make this a
//! thermoelastic problem rather than a conduction one.
//!
//! Under `spall_model = "fail"` a failed particle conducts no heat: the same block with its hot
//! half marked failed keeps every temperature as it was.

use super::common;
use coldspray::scene::geometry;
use coldspray::sph::Simulation;
use coldspray::sph::plan::{self, BodyPlan, Plan};
use coldspray::sph::tensor::Vec2;

/// erf by Abramowitz & Stegun 7.1.26 (absolute error < 1.5e-7).
fn erf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.3275911 * x.abs());
    let y = 1.0
        - (((((1.061405429 * t - 1.453152027) * t) + 1.421413741) * t - 0.284496736) * t + 0.254829592)
            * t
            * (-x * x).exp();
    if x >= 0.0 { y } else { -y }
}

#[test]
fn conduction_matches_error_function_and_conserves_heat() {
    let mut material = common::material("cu_ofhc", true);
    let coldspray::sph::material::Eos::MieGruneisen(mg) = &mut material.eos;
    mg.gamma0 = 0.0;
    let k = material.thermal.conductivity_w_per_m_k.expect("copper has a conductivity");
    let c_p = material.thermal.specific_heat_j_per_kg_k;
    let rho = material.reference_density();
    let alpha = k / (rho * c_p);
    let dp = 1e-6;
    let (nx, ny) = (60usize, 10usize);
    let lattice = geometry::rectangle(Vec2::new(-0.5 * nx as f64 * dp, 0.0), nx, ny, dp, 0);
    // Diffusion length 2√(α t) = 8 Δp.
    let t_end = (8.0 * dp).powi(2) / (4.0 * alpha);
    let plan = Plan {
        geometry: coldspray::sph::plan::Geometry::PlaneStrain,
        axis_images: Default::default(),
        axis_guard: Default::default(),
        spall_model: Default::default(),
        name: "conduction".into(),
        smoothing_length_m: 1.3 * dp,
        bodies: vec![BodyPlan::new("block", material, dp, lattice, Vec2::zeros(), 300.0)],
        time: plan::TimeControl {
            end_time_s: t_end,
            courant: 0.3,
            acceleration_factor: 0.25,
            max_steps: 1_000_000,
            max_energy_drift: 0.05,
            integrator: Default::default(),
        },
        output: plan::OutputControl { snapshot_interval_s: t_end, history_interval_s: t_end },
        artificial_viscosity: None,
        artificial_stress: None,
        thermal: Some(plan::Thermal { taylor_quinney: 0.9, conduction: true }),
        contact: None,
        wall: None,
    };
    let (t1, t2) = (400.0, 300.0);
    let mut sim = Simulation::new(plan);
    for i in 0..sim.particles.len() {
        let x = sim.particles.state.x[i].x;
        sim.particles.state.temperature.as_mut().unwrap()[i] = if x < 0.0 { t1 } else { t2 };
    }
    let heat = |sim: &Simulation| -> f64 {
        sim.particles.m.iter().zip(sim.particles.state.temperature.as_ref().unwrap()).map(|(m, t)| m * c_p * t).sum()
    };
    let q0 = heat(&sim);
    while !sim.finished() {
        sim.step().expect("conduction runs");
    }
    let q1 = heat(&sim);
    assert!((q1 - q0).abs() < 1e-12 * q0, "heat {q0} → {q1}");
    let (t_now, e_now) = (sim.particles.state.temperature.as_ref().unwrap(), &sim.particles.state.e);
    for i in 0..sim.particles.len() {
        let t_start = if sim.particles.state.x[i].x < 0.0 { t1 } else { t2 };
        let expected = c_p * (t_now[i] - t_start);
        assert!(
            (e_now[i] - expected).abs() < 1e-6 * c_p * (t1 - t2),
            "particle {i}: e {} J/kg, c_p ΔT {expected}",
            e_now[i]
        );
    }
    // Compare along a row in the middle of the block height (its top and bottom are adiabatic
    // free surfaces, which do not disturb a 1D profile).
    let temp = sim.particles.state.temperature.as_ref().unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..sim.particles.len() {
        let x = sim.particles.state.x[i];
        if (x.y - 5.5 * dp).abs() < 0.25 * dp && x.x.abs() < 20.0 * dp {
            let exact = 0.5 * (t1 + t2) - 0.5 * (t1 - t2) * erf(x.x / (2.0 * (alpha * sim.time_s).sqrt()));
            worst = worst.max((temp[i] - exact).abs() / (t1 - t2));
        }
    }
    eprintln!("conduction: worst error {:.3} % of the jump", 100.0 * worst);
    // Tolerance 2 % of the jump: the initial step is resolved by one particle spacing, a quarter
    // of the diffusion length, and Brookshaw's Laplacian is second order on a regular lattice.
    assert!(worst < 0.02, "worst error {worst} of the temperature jump");
}

/// The block of the error-function test with its left half failed (`SpallModel::Fail`, the flags
/// set by hand): no pair with a failed side conducts, so nothing changes, to the bit.
#[test]
fn a_failed_particle_conducts_no_heat() {
    let mut material = common::material("cu_ofhc", true);
    let coldspray::sph::material::Eos::MieGruneisen(mg) = &mut material.eos;
    mg.gamma0 = 0.0;
    let dp = 1e-6;
    let (nx, ny) = (20usize, 6usize);
    let lattice = geometry::rectangle(Vec2::new(-0.5 * nx as f64 * dp, 0.0), nx, ny, dp, 0);
    let t_end = 2e-9;
    let mut plan = common::single_body_plan(
        "failed-conduction",
        plan::Geometry::PlaneStrain,
        BodyPlan::new("block", material, dp, lattice, Vec2::zeros(), 300.0),
        1.3 * dp,
        t_end,
    );
    plan.artificial_viscosity = None;
    plan.thermal = Some(plan::Thermal { taylor_quinney: 0.9, conduction: true });
    plan.spall_model = plan::SpallModel::Fail;
    let mut sim = Simulation::new(plan);
    let left: Vec<bool> = sim.particles.state.x.iter().map(|x| x.x < 0.0).collect();
    for (i, &l) in left.iter().enumerate() {
        sim.particles.state.temperature.as_mut().unwrap()[i] = if l { 400.0 } else { 300.0 };
    }
    sim.particles.state.failed = Some(left.clone());
    let t0 = sim.particles.state.temperature.clone().unwrap();
    let mut steps = 0;
    while !sim.finished() {
        sim.step().expect("the block stays at rest");
        steps += 1;
    }
    assert!(steps > 10, "{steps} steps");
    assert_eq!(sim.particles.state.temperature.as_ref().unwrap(), &t0, "no heat crosses a failed particle");
    assert!(sim.particles.state.e.iter().all(|&e| e == 0.0), "and none enters e");
}
