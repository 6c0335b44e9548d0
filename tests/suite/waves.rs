//! Plane-strain longitudinal wave speed c_L = sqrt((K + 4G/3)/ρ).
//!
//! A block of elastic aluminium at rest on the right half and moving at v0 on the left half: two
//! fronts leave x = 0 at ±c_L, with particle velocity v0/2 between them. The front position on
//! the mid-line is where v_x crosses v0/4 (half the jump), found by linear interpolation; its
//! speed between two times is compared with c_L. The block is tall enough that release waves from
//! the free top and bottom faces do not reach the mid-line before the second time.

use super::common;
use coldspray::scene::geometry;
use coldspray::sph::Simulation;
use coldspray::sph::plan::BodyPlan;
use coldspray::sph::tensor::Vec2;

fn front_position(sim: &Simulation, row_y: f64, dp: f64, v0: f64) -> f64 {
    let st = &sim.particles.state;
    let mut row: Vec<(f64, f64)> = (0..sim.particles.len())
        .filter(|&i| (sim.plan.bodies[0].lattice.positions[i].y - row_y).abs() < 0.25 * dp)
        .map(|i| (st.x[i].x, st.v[i].x))
        .filter(|(x, _)| *x > 0.0)
        .collect();
    row.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Last crossing of v0/4 going right (the front is where the velocity falls to zero).
    let level = 0.25 * v0;
    for w in row.windows(2).rev() {
        let ((x0, v0_), (x1, v1)) = (w[0], w[1]);
        if v0_ >= level && v1 < level {
            return x0 + (level - v0_) / (v1 - v0_) * (x1 - x0);
        }
    }
    panic!("no front found");
}

#[test]
fn longitudinal_wave_speed_in_plane_strain() {
    let material = common::material("al_pure", true);
    let c_l = material.longitudinal_wave_speed();
    let dp = 1e-6;
    let (nx, ny) = (120usize, 100usize);
    let lattice = geometry::rectangle(Vec2::new(-0.5 * nx as f64 * dp, -0.5 * ny as f64 * dp), nx, ny, dp, 0);
    let h = 1.3 * dp;
    let t_end = 35.0 * dp / c_l;
    let body = BodyPlan::new("block", material, dp, lattice, Vec2::zeros(), 293.0);
    let mut plan = common::single_body_plan("wave", coldspray::sph::plan::Geometry::PlaneStrain, body, h, t_end);
    plan.time.max_steps = 100_000;
    plan.output.history_interval_s = t_end / 35.0;
    let mut sim = Simulation::new(plan);
    let v0 = 1.0;
    for i in 0..sim.particles.len() {
        if sim.particles.state.x[i].x < 0.0 {
            sim.particles.state.v[i].x = v0;
        }
    }
    let row_y = 0.5 * dp; // a row next to the mid-line
    let (t1, t2) = (10.0 * dp / c_l, 30.0 * dp / c_l);
    let mut samples = Vec::new();
    for target in [t1, t2] {
        while sim.time_s < target {
            sim.step().expect("the wave runs");
        }
        samples.push((sim.time_s, front_position(&sim, row_y, dp, v0)));
    }
    let speed = (samples[1].1 - samples[0].1) / (samples[1].0 - samples[0].0);
    let err = (speed - c_l).abs() / c_l;
    eprintln!("wave speed {speed:.1} m/s against c_L = {c_l:.1} m/s ({:.2} %)", 100.0 * err);
    // Tolerance 2 %: the front is smeared over a few h by viscosity and the discrete dispersion
    // of SPH at h = 1.3 Δp; its half-amplitude point moves at the long-wave speed to within that.
    assert!(err < 0.02, "wave speed {speed} vs c_L = {c_l}");
}
