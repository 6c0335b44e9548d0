//! A rigid, flat, frictionless wall: the plane y = y_w, the bodies above it.
//!
//! The Taylor-impact references (Taylor 1948; the axisymmetric Johnson–Cook bar of DynELA and
//! Abaqus, which restrain the axial motion of the impact face and leave its radial motion free)
//! strike a rigid frictionless anvil. A lattice of fixed particles is not one: a face particle
//! sliding across it must climb the bumps between wall particles (0.13 Δp high under the pair
//! penalty of `contact`), a lateral resistance like friction. Here each particle meets the plane
//! itself through a penalty on its gap, normal to the wall only:
//! ```text
//! φ_i = ½ k_i (d_i − (y_i − y_w))²⁺ L_i,   F_i = k_i (d_i − (y_i − y_w))⁺ L_i ŷ
//! d_i = Δp_i / 2,   k_i = M_i = ρ0 c_L0² = K + 4G/3
//! ```
//! (J and N per metre of depth in plane strain, L_i = 1; in RZ the ring's circumference
//! L_i = 2π r_i, J and N). d_i puts the particle's cell face on the wall. k_i is the stiffness
//! of `contact`'s pair penalty between two particles of the body's own material, so the contact
//! oscillation is the one the pair penalty already runs stably at; a stiffer "rigid" choice
//! (2M, a rigid half-spacing) made the midpoint rule's energy error of an elastic block striking
//! the wall 25× larger at Courant 0.3 (6.5e-3 against 2.5e-4 of the kinetic energy). A surface
//! particle takes the traction t it is pushed with at an overlap t Δp / M (under 2 % of a
//! spacing at 5 GPa in steel). The wall is fixed, so the force is conservative: its power on the
//! motion is −dφ/dt, booked with the contact's in the interface ledger, and φ is stored interface
//! energy. As for the ring pairs of `contact`, the radial derivative of L_i in RZ (a force
//! ½ k gap² 2π) is left out; it is second order in the overlap.
//! Active when the plan has a wall.

use crate::sph::body::Particles;
use crate::sph::plan::RigidWall;
use crate::sph::tensor::Vec2;
use rayon::prelude::*;

/// The penalty range d_i (m) and stiffness k_i (Pa) of each body's particles.
fn constants(particles: &Particles) -> Vec<(std::ops::Range<usize>, f64, f64)> {
    particles
        .bodies
        .iter()
        .map(|b| {
            let m = b.material.reference_density() * b.material.longitudinal_wave_speed().powi(2);
            (b.range.clone(), 0.5 * b.spacing_m, m)
        })
        .collect()
}

/// Length the wall force of particle at `x` acts along: 1 (per metre) or 2π r (m).
#[inline]
fn length(ring: super::Ring, x: &Vec2) -> f64 {
    match ring {
        super::Ring::PerMetre => 1.0,
        super::Ring::Axisymmetric => 2.0 * std::f64::consts::PI * x.x,
    }
}

/// Add the wall's acceleration at positions `x`, velocities `v` to `dv_dt` and its power
/// m_i a_i · v_i (W/m; W in RZ) to `power`.
pub fn accumulate(
    wall: &RigidWall,
    particles: &Particles,
    (x, v): (&[Vec2], &[Vec2]),
    ring: super::Ring,
    dv_dt: &mut [Vec2],
    power: &mut [f64],
) {
    let m = &particles.m;
    for (range, d, k) in constants(particles) {
        dv_dt[range.clone()].par_iter_mut().zip(&mut power[range.clone()]).enumerate().for_each(|(n, (a, pw))| {
            let i = range.start + n;
            let gap = d - (x[i].y - wall.surface_y_m);
            if gap > 0.0 {
                let ay = k * gap * length(ring, &x[i]) / m[i];
                a.y += ay;
                *pw += m[i] * ay * v[i].y;
            }
        });
    }
}

/// Energy stored in the wall penalty (J per metre in plane strain, J in RZ), summed in index
/// order (bit-identical at any thread count).
pub fn stored_energy(wall: &RigidWall, particles: &Particles, ring: super::Ring) -> f64 {
    let x = &particles.state.x;
    let mut sum = 0.0;
    for (range, d, k) in constants(particles) {
        for i in range {
            let gap = d - (x[i].y - wall.surface_y_m);
            if gap > 0.0 {
                sum += 0.5 * k * gap * gap * length(ring, &x[i]);
            }
        }
    }
    sum
}
