//! Axisymmetric (RZ) solids: known cases of the formulation (`sph::terms::hoop`, the mirrored
//! neighbours of `sph::neighbours`, ring forces of `sph::contact`).

use super::common;
use coldspray::scene::geometry;
use coldspray::sph::Simulation;
use coldspray::sph::material::Strength;
use coldspray::sph::plan::{self, AxisImages, BodyPlan, Geometry, Plan};
use coldspray::sph::tensor::Vec2;
use std::f64::consts::PI;

/// One RZ body: the half r > 0 of a `2 nx` × `ny` rectangle of elastic Al (a cylinder on the
/// axis), no artificial viscosity, stress, heat or contact.
fn cylinder(nx: usize, ny: usize, dp: f64) -> Plan {
    let m = common::material("al_pure", true);
    let full = geometry::rectangle(Vec2::new(-(nx as f64) * dp, 0.0), 2 * nx, ny, dp, 0);
    let keep: Vec<usize> = (0..full.positions.len()).filter(|&k| full.positions[k].x > 0.0).collect();
    let lattice = plan::Lattice {
        positions: keep.iter().map(|&k| full.positions[k]).collect(),
        fixed: vec![false; keep.len()],
        areas_m2: None,
    };
    Plan {
        geometry: Geometry::Axisymmetric,
        axis_images: Default::default(),
        axis_guard: Default::default(),
        spall_model: Default::default(),
        name: "rz-cylinder".into(),
        smoothing_length_m: 1.3 * dp,
        bodies: vec![BodyPlan::new("particle", m, dp, lattice, Vec2::zeros(), 293.0)],
        time: plan::TimeControl {
            end_time_s: 1.0,
            courant: 0.3,
            acceleration_factor: 0.25,
            max_steps: 1_000_000,
            max_energy_drift: 0.05,
            integrator: Default::default(),
        },
        output: plan::OutputControl { snapshot_interval_s: 1.0, history_interval_s: 1.0 },
        artificial_viscosity: None,
        artificial_stress: None,
        thermal: None,
        contact: None,
        wall: None,
    }
}

/// A uniform linear velocity field v = (a r, b z) (radial expansion with axial compression) gives
/// the exact density rate −ρ (a + b + ε̇_θθ) and deviatoric rates 2G (ε̇ − tr ε̇/3) at every
/// particle, next to the axis and at the free surfaces included (the corrected gradient is exact
/// for linear fields; the mirrored neighbours complete the support at the axis), with
/// ε̇_θθ = v_r · r/(r² + (η h)²), which is a within 1.7 % at the first column (the regularisation of
/// 1/r) and within 1e-3 from the third column on.
#[test]
fn uniform_linear_field_gives_exact_rates_including_the_hoop_strain() {
    let dp = 1e-6;
    let (a, b) = (1e3, -2e3);
    let mut sim = Simulation::new(cylinder(6, 8, dp));
    assert!(sim.neighbours.mirror.as_ref().is_some_and(|m| !m.is_empty()), "RZ runs have mirrored pairs");
    for i in 0..sim.particles.len() {
        let x = sim.particles.state.x[i];
        sim.particles.state.v[i] = Vec2::new(a * x.x, b * x.y);
    }
    let g = sim.particles.bodies[0].material.shear_modulus();
    let x = sim.particles.state.x.clone();
    let rho = sim.particles.state.rho.clone();
    let rates = sim.rates_now();
    let mut worst = [0.0f64; 3];
    for i in 0..x.len() {
        // The hoop strain rate the particle sees, from its density rate: the in-plane part of the
        // trace is exact (a + b), so the rest is ε̇_θθ.
        let hoop_rate = -rates.drho_dt[i] / rho[i] - (a + b);
        let tr = a + b + hoop_rate;
        let (sxx, syy) = (2.0 * g * (a - tr / 3.0), 2.0 * g * (b - tr / 3.0));
        let ds = rates.ds_dt[i];
        let scale = 2.0 * g * a.abs();
        assert!(
            (ds.xx - sxx).abs() <= 1e-9 * scale && (ds.yy - syy).abs() <= 1e-9 * scale && ds.xy.abs() <= 1e-9 * scale,
            "particle {i} at {:?}: ds/dt {ds:?} vs ({sxx}, {syy}, 0): the in-plane rates are not exact",
            x[i]
        );
        let column = ((x[i].x / dp - 0.5).round() as usize).min(2);
        worst[column] = worst[column].max((hoop_rate / a - 1.0).abs());
    }
    eprintln!("largest |ε̇_θθ/(v_r/r) − 1| in columns 0, 1, ≥ 2: {worst:?}");
    // The regularisation r/(r² + (0.05 h)²) of 1/r: 1.66 % at r = Δp/2, 0.19 % at 3Δp/2.
    assert!(worst[0] <= 0.017 && worst[1] <= 0.002 && worst[2] <= 1e-3, "{worst:?}");
}

/// The radial acceleration over p/(ρh) of a uniform pressure (ρ = 1.01 ρ0 everywhere, no
/// deviatoric stress), largest in the first, second and third-and-later columns, with the mirror
/// images across the axis carrying `images`. Particles within 4h of the outer free surfaces are
/// left out (2h for their own support, 2h for their neighbours', whose corrections B_j differ
/// there); the axial acceleration must vanish there to round-off.
fn uniform_pressure_residual(images: AxisImages) -> [f64; 3] {
    let dp = 1e-6;
    let (nx, ny) = (8, 14);
    let mut plan = cylinder(nx, ny, dp);
    plan.axis_images = images;
    let mut sim = Simulation::new(plan);
    for r in sim.particles.state.rho.iter_mut() {
        *r *= 1.01;
    }
    let x = sim.particles.state.x.clone();
    let h = sim.kernel.h;
    let (rho, top, outer) = (sim.particles.state.rho[0], ny as f64 * dp, nx as f64 * dp);
    let rates = sim.rates_now().dv_dt.clone();
    let p = sim.particles.p[0];
    assert!(p > 1e8, "the compressed body is under pressure: {p} Pa");
    let scale = p / (rho * h);
    let mut worst = [0.0f64; 3];
    for i in 0..x.len() {
        if x[i].x < outer - 4.0 * h && x[i].y > 4.0 * h && x[i].y < top - 4.0 * h {
            assert!(rates[i].y.abs() <= 1e-9 * scale, "particle {i} at {:?}: axial {:e}", x[i], rates[i].y);
            let column = ((x[i].x / dp - 0.5).round() as usize).min(2);
            worst[column] = worst[column].max(rates[i].x.abs() / scale);
        }
    }
    assert!(worst[2] > 0.0, "the third column is inside the tested region");
    worst
}

/// A uniform pressure accelerates nothing inside the body, to the first order of the ring
/// weights: the weighted pair sum of a uniform stress is (σ_rr, σ_rz)/r and the hoop force
/// −σ_θθ/(ρ r) takes it back. With reflected mirror images (r_j' = |x_j'|, the default) the ring
/// ratio (r_i + r_j')/(2 r_i) has a kink at the axis, and the residual in units of p/(ρ h) is
/// +1.46 (outward) in the first column, −0.10 in the second and −0.032 in the third, independent
/// of the spacing — a known defect of ring-weighted (η = 2π r ρ) SPH near the axis (García-Senz
/// et al. 2009 correct the kernel there), bounded here so that it cannot grow unseen. With signed
/// images (r_j' = −r_j, the odd extension of r, under which the ring ratio is 1 + (x_j − x_i)/(2 r_i)
/// for every neighbour, so the corrected gradient's own identity balances the pair sum) what is
/// left is the regularisation of 1/r (1.7 % of 1/r at the first column, i.e. 0.044 p/(ρh)):
/// measured 0.043, 1.6e-3, 3.5e-4.
#[test]
fn uniform_pressure_near_the_axis_is_balanced() {
    let reflected = uniform_pressure_residual(AxisImages::Reflected);
    let signed = uniform_pressure_residual(AxisImages::Signed);
    eprintln!("radial residual over p/(ρh) in columns 0, 1, ≥ 2: reflected {reflected:?}, signed {signed:?}");
    assert!(reflected[2] <= 0.05 && reflected[1] <= 0.2 && reflected[0] <= 2.0, "reflected: {reflected:?}");
    assert!(signed[2] <= 1e-3 && signed[1] <= 5e-3 && signed[0] <= 0.05, "signed: {signed:?}");
}

/// The pair sums' two round-off invariants on a disordered state (positions jittered by up to
/// 0.1 Δp, velocities up to 10 m/s, density ±1 %, deviatoric stress up to 20 MPa; no viscosity):
/// the power balance Σ m_i (v_i·dv_i/dt + de_i/dt) = 0 (the Bonet–Lok pair with the hoop terms,
/// whose powers cancel) and the axial force Σ m_i dv_z,i/dt = 0 (no fixed particles, no contact),
/// each over the sum of the magnitudes of its terms. Reflected images keep both to round-off.
/// Signed images do not: the weight of a mirrored pair (i, j') is antisymmetric in i and j, so the
/// pair (i, j') and its partner (j, i') no longer cancel; what is left is measured here.
fn invariant_residuals(images: AxisImages) -> (f64, f64) {
    let dp = 1e-6;
    let mut plan = cylinder(6, 10, dp);
    plan.axis_images = images;
    let mut sim = Simulation::new(plan);
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let st = &mut sim.particles.state;
    for i in 0..st.x.len() {
        st.x[i] += Vec2::new(uniform(), uniform()) * (0.1 * dp);
        st.v[i] = Vec2::new(uniform(), uniform()) * 10.0;
        st.rho[i] *= 1.0 + 0.01 * uniform();
        st.s[i].xx = 2e7 * uniform();
        st.s[i].yy = 2e7 * uniform();
        st.s[i].xy = 2e7 * uniform();
    }
    let (v, m) = (sim.particles.state.v.clone(), sim.particles.m.clone());
    let rates = sim.rates_now();
    let (mut power, mut power_scale, mut axial, mut axial_scale) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..v.len() {
        let (kinetic, internal) = (m[i] * v[i].dot(&rates.dv_dt[i]), m[i] * rates.de_dt[i]);
        power += kinetic + internal;
        power_scale += kinetic.abs() + internal.abs();
        axial += m[i] * rates.dv_dt[i].y;
        axial_scale += (m[i] * rates.dv_dt[i].y).abs();
    }
    (power.abs() / power_scale, axial.abs() / axial_scale)
}

/// Reflected images: both invariants to round-off (measured 8e-18 and 7e-18). Signed images:
/// measured 1.7e-3 of the power and 1.8e-3 of the axial force on this state; bounded at 10 times that (the price of the
/// balanced pressure, stated in `AxisImages::Signed`).
#[test]
fn mirror_images_and_the_round_off_invariants() {
    let reflected = invariant_residuals(AxisImages::Reflected);
    let signed = invariant_residuals(AxisImages::Signed);
    eprintln!("power and axial-force residuals: reflected {reflected:?}, signed {signed:?}");
    assert!(reflected.0 <= 1e-12 && reflected.1 <= 1e-12, "reflected: {reflected:?}");
    assert!(signed.0 > 1e-9 || signed.1 > 1e-9, "signed images are not exact: {signed:?}");
    assert!(signed.0 <= 1.7e-2 && signed.1 <= 1.8e-2, "signed: {signed:?}");
}

/// The largest density change (fraction) of the first column of rings of the compressed cylinder
/// (ρ = 1.01 ρ0, Monaghan's viscosity α = β = 1) moved to 0.15 h from the axis, over 29.4 ns
/// (400 CFL steps of C = 0.3), at Courant number `courant`; the solver's diagnosis if it stops.
fn first_column_breathing(courant: f64) -> Result<f64, String> {
    let dp = 1e-6;
    let mut plan = cylinder(8, 14, dp);
    plan.time.courant = courant;
    plan.artificial_viscosity = Some(plan::ArtificialViscosity { alpha: 1.0, beta: 1.0, eta_sq: 0.01, balsara: false });
    let h = plan.smoothing_length_m;
    for x in &mut plan.bodies[0].lattice.positions {
        if x.x < dp {
            x.x = 0.15 * h;
        }
    }
    let mut sim = Simulation::new(plan);
    for r in sim.particles.state.rho.iter_mut() {
        *r *= 1.01;
    }
    let first: Vec<usize> = (0..sim.particles.len()).filter(|&i| sim.particles.state.x[i].x < 0.5 * dp).collect();
    assert_eq!(first.len(), 14, "one column of rings at 0.15 h");
    let rho0: Vec<f64> = first.iter().map(|&i| sim.particles.state.rho[i]).collect();
    let mut worst: f64 = 0.0;
    while sim.time_s < 29.4e-9 {
        sim.step().map_err(|e| e.to_string())?;
        for (k, &i) in first.iter().enumerate() {
            worst = worst.max((sim.particles.state.rho[i] / rho0[k] - 1.0).abs());
        }
    }
    Ok(worst)
}

/// A ring closer to the axis than the lattice puts one is a spring of frequency ω = c/r (moving
/// out it thins, loses pressure, and the hoop force pulls it back), faster than the CFL step
/// resolves below ~0.3 h, and the midpoint rule amplifies an undamped mode by
/// (1 + (ω Δt)⁴/4)^½ a step; so the step is also bounded by ω Δt ≤ 1 (`integrate`). With the
/// first column at 0.15 h (ω Δt ≈ 2 at the CFL step of C = 0.3) the rings breathe by the same
/// amount at C = 0.3 as at C = 0.05 (measured 2.34 % and 2.29 %). Without the bound the C = 0.3
/// run stopped at step 67 with a density diagnosis (the first ring at ρ0/6); this is what
/// stopped Al on steel at 1050 m/s, 28 cells, with Balsara's switch.
#[test]
fn a_ring_next_to_the_axis_does_not_ring_up() {
    let coarse = first_column_breathing(0.3).unwrap_or_else(|e| panic!("C = 0.3: the first column rang up: {e}"));
    let fine = first_column_breathing(0.05).unwrap_or_else(|e| panic!("C = 0.05: {e}"));
    eprintln!("first column at 0.15 h: largest density change {coarse:.3e} at C = 0.3, {fine:.3e} at C = 0.05");
    assert!(fine > 1e-3, "the first column should breathe: {fine:e}");
    assert!((coarse - fine).abs() < 0.1 * fine, "C = 0.3 gives {coarse:.3e}, C = 0.05 {fine:.3e}");
}

/// Ring masses: every particle of an RZ body is a ring of mass 2π r ρ0 Δp², so a bar's mass is
/// exactly ρ π D² L / 4 (its lattice fills the cylinder), and a particle's is ρ π D³/6 up to the
/// staircase of its lattice (cells whose centre lies inside the circle: +0.95 % at 20 cells,
/// +5.5 % at 16, −0.07 % at 28, no sign and no order — the same staircase as plane strain's disc).
#[test]
fn ring_masses_give_the_volume_of_the_solid_of_revolution() {
    let bar = common::plan(
        "studies/cu-steel-700.toml",
        &[
            "geometry=\"axisymmetric\"",
            "particle.shape=\"bar\"",
            "particle.length_m=40e-6",
            "resolution.particles_per_diameter=10",
        ],
    );
    let sim = Simulation::new(bar.clone());
    let rho0 = sim.particles.bodies[0].material.reference_density();
    let (d, l) = (25e-6, 40e-6);
    let mass: f64 = sim.particles.bodies[0].range.clone().map(|i| sim.particles.m[i]).sum();
    let exact = rho0 * PI * d * d * l / 4.0;
    assert!((mass / exact - 1.0).abs() < 1e-12, "bar mass {mass:e} vs {exact:e}");

    let sphere = common::plan(
        "studies/cu-steel-700.toml",
        &["geometry=\"axisymmetric\"", "resolution.particles_per_diameter=20"],
    );
    assert_eq!(sphere.geometry, Geometry::Axisymmetric);
    assert!(
        sphere.bodies.iter().all(|b| b.lattice.positions.iter().all(|x| x.x > 0.0)),
        "nothing on or across the axis"
    );
    let sim = Simulation::new(sphere);
    let mass: f64 = sim.particles.bodies[0].range.clone().map(|i| sim.particles.m[i]).sum();
    let exact = rho0 * PI * d.powi(3) / 6.0;
    assert!(
        (mass / exact - 1.0).abs() < 0.02,
        "sphere mass {mass:e} vs {exact:e}: {:+.2} %",
        100.0 * (mass / exact - 1.0)
    );
    assert!((sim.plan.diameter_m(0) - d).abs() < 1e-12 * d, "the RZ lattice resolves the full diameter");
}

/// Contact between rings conserves axial momentum to round-off: two single-ring bodies (so that
/// nothing but the contact acts: no same-body pairs, no mirrored pairs within reach, no stress
/// yet) overlap obliquely at different radii, r = 1.5 and 2.2 Δp; each pair force acts on both
/// rings over the same circumference 2π r̄, so Σ m_i a_i,z = 0 (weighing each ring's force by its
/// own radius would leave a net axial force of (r_i − r_j)/r̄ ≈ 40 % of the pair force).
#[test]
fn ring_contact_conserves_axial_momentum() {
    let dp = 1e-6;
    let m = common::material("al_pure", true);
    let ring = |x: Vec2| plan::Lattice { positions: vec![x], fixed: vec![false], areas_m2: None };
    let plan = Plan {
        geometry: Geometry::Axisymmetric,
        axis_images: Default::default(),
        axis_guard: Default::default(),
        spall_model: Default::default(),
        name: "two-rings".into(),
        smoothing_length_m: 1.3 * dp,
        bodies: vec![
            BodyPlan::new("particle", m.clone(), dp, ring(Vec2::new(1.5 * dp, 0.6 * dp)), Vec2::new(0.0, -50.0), 293.0),
            BodyPlan::new("substrate", m, dp, ring(Vec2::new(2.2 * dp, 0.0)), Vec2::zeros(), 293.0),
        ],
        time: plan::TimeControl {
            end_time_s: 1e-7,
            courant: 0.3,
            acceleration_factor: 0.25,
            max_steps: 1_000_000,
            max_energy_drift: 1.0,
            integrator: Default::default(),
        },
        output: plan::OutputControl { snapshot_interval_s: 1.0, history_interval_s: 1.0 },
        artificial_viscosity: None,
        artificial_stress: None,
        thermal: None,
        contact: Some(plan::Contact { viscosity: false, cohesive_zone: None }),
        wall: None,
    };
    let mut sim = Simulation::new(plan);
    assert!(sim.neighbours.mirror.as_ref().is_some_and(|m| m.is_empty()), "no image within reach");
    assert!(sim.contact_stored_energy() > 0.0, "the rings overlap");
    let m = sim.particles.m.clone();
    let a = sim.rates_now().dv_dt.clone();
    let force = m[0] * a[0].y;
    assert!(force.abs() > 0.0, "the contact pushes");
    let net = m[0] * a[0].y + m[1] * a[1].y;
    assert!(net.abs() <= 1e-12 * force.abs(), "net axial force {net:e} against a pair force of {force:e}");
}

/// An RZ run is bit-identical at one and two threads.
#[test]
fn rz_results_are_identical_at_one_and_two_threads() {
    let run = |threads: usize| {
        let plan = common::plan(
            "studies/cu-steel-700.toml",
            &["geometry=\"axisymmetric\"", "resolution.particles_per_diameter=8", "time.end_time_s=25e-9"],
        );
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut sim = Simulation::new(plan);
            sim.run(|_| {}).unwrap();
            (sim.particles.state.x.clone(), sim.particles.state.v.clone(), sim.particles.state.e.clone(), sim.step)
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.3 > 10);
    assert_eq!(a, b);
}

/// Case A as a sphere (`studies/cu-steel-700-rz.toml`, its default 20 cells, 0–250 ns): every
/// invariant holds (the run would stop otherwise), the energy budget closes within 1 % of the
/// initial kinetic energy (measured 1.8e-3; 2.6e-3 and 2.4e-3 at 12 and 16 cells: the ring-weighted
/// pair terms, hoop terms and ring contact are conservative, what remains is the integrator's),
/// and the particle has flattened and come to rest against the substrate or left it slowly.
#[test]
fn case_a_as_a_sphere_keeps_its_invariants_and_closes_its_energy_budget() {
    let plan = common::plan("studies/cu-steel-700-rz.toml", &[]);
    assert_eq!(plan.geometry, Geometry::Axisymmetric);
    let mut sim = Simulation::new(plan);
    let e0 = coldspray::sph::diagnostics::energy(&sim);
    sim.run(|_| {}).unwrap();
    let e1 = coldspray::sph::diagnostics::energy(&sim);
    let error = (e1.total_j_per_m - e0.total_j_per_m).abs() / e0.kinetic_j_per_m;
    let inv = sim.invariants;
    eprintln!(
        "RZ Case A: energy error {error:.3e} of KE0, KE {:.4} KE0, {} steps, {inv:?}",
        e1.kinetic_j_per_m / e0.kinetic_j_per_m,
        sim.step
    );
    assert!(error < 1e-2, "energy error {error:e} of KE0");
    assert!(e1.kinetic_j_per_m < 0.02 * e0.kinetic_j_per_m, "the particle has stopped");
    let o = coldspray::study::observables::impact(&sim);
    assert!(o.flattening_ratio > 1.3 && o.height_ratio < 0.7 && o.crater_depth_m > 0.0, "{o:?}");
}

/// Hertz's elastic impact of a sphere on a half-space (Johnson, Contact Mechanics, 1985, §11.4):
/// F = (4/3) E* √R δ^{3/2} gives the largest approach δ* = (15 m v² / (16 E* √R))^{2/5} and the
/// contact time t_c = 2.94 δ*/v, with 1/E* = (1 − ν1²)/E1 + (1 − ν2²)/E2 and m the sphere's mass
/// (the half-space does not move). Returns t_c (s).
fn hertz_contact_time(m: &coldspray::sph::material::Material, radius_m: f64, speed: f64) -> f64 {
    let (k, g) = (m.bulk_modulus(), m.shear_modulus());
    let e = 9.0 * k * g / (3.0 * k + g);
    let nu = (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g));
    let e_star = e / (2.0 * (1.0 - nu * nu));
    let mass = m.reference_density() * 4.0 / 3.0 * std::f64::consts::PI * radius_m.powi(3);
    let approach = (15.0 * mass * speed * speed / (16.0 * e_star * radius_m.sqrt())).powf(0.4);
    2.94 * approach / speed
}

/// Contact time of an elastic (plasticity off) 42CrMo4 sphere of 25 µm on an elastic 42CrMo4
/// block at 100 m/s in RZ, against Hertz. At 100 m/s the largest approach is 9 % of the radius
/// (contact radius 0.31 R, within Hertz's small-contact assumption) and the contact lasts about 8
/// longitudinal transit times of the sphere (quasi-static enough). The contact time is measured
/// from the first to the last instant a cross-body pair overlaps (stored contact energy > 0).
fn rz_contact_time(cells: u32) -> (f64, f64) {
    let cells = format!("resolution.particles_per_diameter={cells}");
    let mut plan = common::plan(
        "studies/cu-steel-700-rz.toml",
        &[
            "particle.material=steel_42crmo4",
            "substrate.material=steel_42crmo4",
            "particle.velocity_m_per_s=100",
            "particle.gap_spacings=1",
            "substrate.width_diameters=4",
            "substrate.height_diameters=3",
            &cells,
            "time.end_time_s=100e-9",
        ],
    );
    // Artificial viscosity stays on, as in every study (without it the ring on the axis at the
    // contact point loses internal energy below zero: the near-axis defect of `terms::hoop`).
    plan.thermal = None;
    plan.artificial_stress = None;
    for b in &mut plan.bodies {
        b.material.strength = Strength::Elastic { shear_modulus_pa: b.material.shear_modulus() };
    }
    let radius = 0.5 * 25e-6;
    let expected = hertz_contact_time(&plan.bodies[0].material, radius, 100.0);
    let mut sim = Simulation::new(plan);
    sim.coast(sim.free_flight_time());
    let (mut first, mut last) = (None, None);
    while !sim.finished() {
        sim.step().unwrap_or_else(|e| panic!("run failed: {e}"));
        if sim.contact_stored_energy() > 0.0 {
            first.get_or_insert(sim.time_s);
            last = Some(sim.time_s);
        }
    }
    (last.unwrap() - first.expect("the sphere reached the block"), expected)
}

/// Ladder (contact time over Hertz's): 0.785 / 0.939 / 0.955 at 20 / 40 / 60 cells across,
/// approaching from below (the lattice sphere's flat bottom row makes the first contact stiffer);
/// a substrate twice as wide and deep moves the 40-cell value by 0.1 %, so the finite block is not
/// the cause. The tolerance at 40 cells, 8 %, is the measured 6.1 % plus the change to 60 cells.
#[test]
fn elastic_sphere_contact_time_approaches_hertz() {
    let (coarse, hertz) = rz_contact_time(20);
    let (fine, _) = rz_contact_time(40);
    let (e_coarse, e_fine) = ((coarse / hertz - 1.0).abs(), (fine / hertz - 1.0).abs());
    assert!(e_fine < 0.08, "40 cells: contact time {:.3} ns against Hertz {:.3} ns", fine * 1e9, hertz * 1e9);
    assert!(e_fine < e_coarse, "no closer to Hertz at 40 cells ({e_fine:.3}) than at 20 ({e_coarse:.3})");
}

/// Verney's imploding shell (after Spheral's `Verney-RZ.py`; Howell & Ball 2002): a beryllium
/// shell R0 = 8 cm, R1 = 10 cm, rigid–perfectly plastic and incompressible in the analysis, given
/// v = −u0 (R0/R)² R̂ with u0 = √(4 Y R1 F / (3 ρ (R1 − R0))),
/// F = ∫_λ^1 x² ln(1 + 3(α + α² + α³)/x³) dx, α = R1/R0 − 1, comes to rest with its inner radius
/// at λ R0; here λ = 1/2. The inner radius of the run is inferred from the mean radius R_c of the
/// innermost lattice layer by incompressibility, r_in³ = R_c³ − ((R0 + Δp/2)³ − R0³), and taken
/// at its smallest over 0–150 µs (after it the elastic shell rings about its rest radius).
/// Returns (r_in, R0 λ) in m.
fn verney_inner_radius(layers: usize) -> (f64, f64) {
    let (r0, r1, lambda) = (0.08, 0.10, 0.5);
    let alpha = r1 / r0 - 1.0;
    let k = 3.0 * (alpha + alpha * alpha + alpha * alpha * alpha);
    let f = |x: f64| x * x * (1.0 + k / (x * x * x)).ln();
    let n = 1000;
    let h = (1.0 - lambda) / n as f64;
    let simpson: f64 = (0..=n)
        .map(|i| {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * f(lambda + i as f64 * h)
        })
        .sum::<f64>()
        * h
        / 3.0;
    let material = common::material("be_verney", false);
    let (rho, yield_pa) = (material.reference_density(), 330.0e6);
    let u0 = (4.0 * yield_pa * r1 * simpson / (3.0 * rho * (r1 - r0))).sqrt();
    let dp = (r1 - r0) / layers as f64;
    let cells = (r1 / dp).round() as usize;
    let mut positions = Vec::new();
    for j in 0..2 * cells {
        for i in 0..cells {
            let x = Vec2::new((i as f64 + 0.5) * dp, (j as f64 + 0.5) * dp - r1);
            if x.norm() > r0 && x.norm() < r1 {
                positions.push(x);
            }
        }
    }
    let n_particles = positions.len();
    let lattice = plan::Lattice { positions: positions.clone(), fixed: vec![false; n_particles], areas_m2: None };
    let body = BodyPlan::new("shell", material, dp, lattice, Vec2::zeros(), 293.0);
    let plan = common::single_body_plan("verney", Geometry::Axisymmetric, body, 1.3 * dp, 150e-6);
    let mut sim = Simulation::new(plan);
    for (v, x) in sim.particles.state.v.iter_mut().zip(&positions) {
        let r = x.norm();
        *v = -x / r * (u0 * (r0 / r).powi(2));
    }
    let inner: Vec<usize> = (0..n_particles).filter(|&i| positions[i].norm() < r0 + dp).collect();
    let volume_inside_centres = (r0 + 0.5 * dp).powi(3) - r0.powi(3);
    let mut smallest = f64::INFINITY;
    while !sim.finished() {
        sim.step().unwrap_or_else(|e| panic!("run failed: {e}"));
        let mean = inner.iter().map(|&i| sim.particles.state.x[i].norm()).sum::<f64>() / inner.len() as f64;
        smallest = smallest.min((mean.powi(3) - volume_inside_centres).cbrt());
    }
    (smallest, lambda * r0)
}

/// Ladder (smallest inner radius against the analytic 4 cm): +0.28 / −0.99 / −1.28 % at 10 / 20 /
/// 30 layers across the shell; observed order 1.7, Richardson estimate −1.6 % (the run is
/// elastic–plastic and slightly compressible, the analysis rigid–plastic and incompressible). The
/// tolerance at 20 layers, 2 %, is that estimate plus the 20-layer value's distance from it.
#[test]
fn verney_shell_stops_at_half_its_inner_radius() {
    let (r, expected) = verney_inner_radius(20);
    assert!(
        (r / expected - 1.0).abs() < 0.02,
        "inner radius {:.4} cm against the analytic {:.4} cm",
        r * 100.0,
        expected * 100.0
    );
}

/// In RZ the interface is an area: two cylinders of radius R = n Δp resting face to face (surface
/// rows one spacing apart) touch over π R², the first row's rings Σ 2π (k + ½) Δp · Δp = π n² Δp².
#[test]
fn rz_contact_area_of_two_cylinders_face_to_face_is_pi_r_squared() {
    let (n, dp) = (12, 1e-6);
    let mut plan = common::two_blocks("cu_ofhc", n, 6, 6, 2, dp, Vec2::zeros(), Some(plan::Contact::default()), 1e-9);
    plan.geometry = Geometry::Axisymmetric;
    let sim = Simulation::new(plan);
    let (contact, bonded) = coldspray::study::observables::interface_areas(&sim).expect("RZ has areas");
    let expected = PI * (n as f64 * dp).powi(2);
    assert!((contact / expected - 1.0).abs() < 1e-12, "contact area {contact:.6e} against π R² = {expected:.6e}");
    assert_eq!(bonded, 0.0);
}

/// The first column of the cylinder (with Monaghan's viscosity, C = 0.05: the undamped ring next
/// to the axis costs the midpoint rule 0.16–0.19 of this small kinetic energy at C = 0.3, with
/// or without a guard) set moving radially at `speed` (m/s, negative inward) for 20 ns, under
/// the axis guard `guard`: the smallest r_i/h of the first column, the smallest r_i over its ring
/// bound (m_i/(8π ρ_i))^(1/3) at any step, the guard's hits and the energy error over the initial
/// kinetic energy.
fn radial_first_column(guard: plan::AxisGuard, speed: f64) -> Result<(f64, f64, u64, f64), String> {
    let dp = 1e-6;
    let mut plan = cylinder(8, 14, dp);
    plan.axis_guard = guard;
    plan.time.courant = 0.05;
    plan.artificial_viscosity = Some(plan::ArtificialViscosity { alpha: 1.0, beta: 1.0, eta_sq: 0.01, balsara: false });
    let mut sim = Simulation::new(plan);
    let first: Vec<usize> = (0..sim.particles.len()).filter(|&i| sim.particles.state.x[i].x < dp).collect();
    for &i in &first {
        sim.particles.state.v[i] = Vec2::new(speed, 0.0);
    }
    let start = coldspray::sph::diagnostics::energy(&sim);
    let (mut closest, mut over_bound) = (f64::INFINITY, f64::INFINITY);
    while sim.time_s < 20e-9 {
        sim.step().map_err(|e| e.to_string())?;
        for &i in &first {
            let st = &sim.particles.state;
            let bound = (sim.particles.m[i] / (8.0 * PI * st.rho[i])).cbrt();
            closest = closest.min(st.x[i].x / sim.kernel.h);
            over_bound = over_bound.min(st.x[i].x / bound);
        }
    }
    let end = coldspray::sph::diagnostics::energy(&sim);
    let error = (end.total_j_per_m - start.total_j_per_m).abs() / start.kinetic_j_per_m;
    Ok((closest, over_bound, sim.counters.axis_guard_hits, error))
}

/// `axis_guard = "ring"`: no ring comes nearer the axis than its own cross-section allows,
/// r ≥ (m/(8π ρ))^(1/3) (the first lattice column lies on that bound at ρ0), and the inward
/// motion the guard stops becomes heat, so kinetic plus internal energy close as well as they do
/// with the kernel bound, which here never acts (the hoop compression turns the column before it
/// gets near 0.05 h). Measured (closest r/h, r/bound, hits, energy error/KE0): driven inward at
/// 30 m/s, kernel (0.383, 0.9975, 0, 1.4e-4), ring (0.385, 1.0, 70, 3.1e-6); driven outward,
/// kernel (0.384, 0.9987, 0, 2.0e-4), ring (0.384, 1.0, 168, 3.0e-4).
#[test]
fn the_ring_guard_keeps_a_ring_off_the_axis_and_the_energy_budget_closed() {
    for speed in [-30.0, 30.0] {
        let kernel = radial_first_column(plan::AxisGuard::Kernel, speed).unwrap();
        let ring = radial_first_column(plan::AxisGuard::Ring, speed).unwrap();
        eprintln!(
            "{speed} m/s: closest r/h, smallest r/bound, hits, energy error/KE0: kernel {kernel:?}, ring {ring:?}"
        );
        assert!(ring.1 >= 1.0 - 1e-12, "a ring came nearer the axis than its bound: {ring:?}");
        assert!(ring.2 > 0, "the first column meets its bound: {ring:?}");
        assert!(kernel.1 < 1.0, "without the ring bound the column comes inside it: {kernel:?}");
        assert!(ring.3 <= 1e-3 && kernel.3 <= 1e-3, "energy: ring {ring:?}, kernel {kernel:?}");
    }
}
