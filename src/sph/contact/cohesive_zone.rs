//! Dugdale–Barenblatt cohesive zone between bodies (Dugdale 1960; Barenblatt 1962; used for
//! cold-spray adhesion by Manap, Okabe & Ogawa 2011):
//! ```text
//! traction t(δ) = σ0   for 0 < δ < δc,   0 otherwise;   broken for good once δ ≥ δc
//! ```
//! so that opening a unit area of interface costs ∫ t dδ = σ0 δc (the work of adhesion).
//!
//! Bonds. Each particle bonds to its nearest particle of another body once that one is in contact,
//! `r_ij ≤ 1.5 d_ij` ([`super::CONTACT_RANGE`]; d_ij = (√(m_i/ρ_i) + √(m_j/ρ_j))/2 is the current
//! particle spacing). Across an SPH interface the two surface layers settle about 1.1 d apart,
//! pushed by the kernel-range contact pressure, while the next layer lies 2 d away or more: the
//! range picks the surface layer and only it. The seed's "within 2h" would bond two or three layers
//! at once and count the interface that many times over. The opening is measured from the distance
//! at which the bond formed, δ = r_ij − r⁰_ij, because δc (~10 nm) is far below the particle
//! spacing (~1 µm). A broken bond never forms again. Bond state is keyed by stable particle ids
//! and lives here only; a plan without `cohesive_zone` has none.
//!
//! Force. The traction acts on each particle's share of the interface, its spacing √(m/ρ) per
//! metre of depth, split evenly over its active bonds; the pair force is the mean of the two
//! sides, F_ij = σ0 (ℓ_i/n_i + ℓ_j/n_j)/2 along the pair axis, so momentum is conserved. In the
//! predictor stage the traction is t(δ) at the current state. In the corrector stage, whose
//! rates make the step, it is the secant traction over the step,
//! [c(δ_end) − c(δ_start)] / (δ_end − δ_start) σ0 with c(δ) = clamp(δ, 0, δc) and δ_end from the
//! start positions advanced with the midpoint velocities: the work the bond does over the step is
//! then σ0 ℓ times the change of clamped opening exactly, even when a bond opens past δc within
//! one step. The time step is also bounded so that no active bond opens by more than δc per step.
//! The work done against bonds is kept in the energy budget (`adhesion_work`).

use super::CONTACT_RANGE;
use crate::sph::neighbours::PairList;
use crate::sph::plan::CohesiveZone;
use crate::sph::tensor::Vec2;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;

/// One bond between particle ids `i < j`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bond {
    pub i: u32,
    pub j: u32,
    /// Distance at which the bond formed (m).
    pub r0: f64,
    pub broken: bool,
}

/// Counts of bond events, for summaries.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct BondCounts {
    pub formed: u64,
    pub broken: u64,
    pub active: u64,
}

/// The bond history of a simulation.
#[derive(Clone, Debug, Default)]
pub struct Bonds {
    pub bonds: Vec<Bond>,
    known: HashSet<(u32, u32)>,
    /// Active bonds per particle.
    pub count: Vec<u32>,
    pub counts: BondCounts,
}

/// Fields the bond loop reads.
pub struct Fields<'a> {
    pub x: &'a [Vec2],
    pub v: &'a [Vec2],
    pub m: &'a [f64],
    pub rho: &'a [f64],
}

/// What the corrector stage needs to form the secant traction: the step and the start positions.
pub struct Secant<'a> {
    pub dt: f64,
    pub x_start: &'a [Vec2],
}

#[inline]
fn clamp_opening(delta: f64, delta_c: f64) -> f64 {
    delta.clamp(0.0, delta_c)
}

impl Bonds {
    pub fn new(n: usize) -> Self {
        Bonds { count: vec![0; n], ..Default::default() }
    }

    /// Form bonds for particles now in contact: each particle bonds to its nearest particle of
    /// another body when that one lies within the contact range (ascending i: deterministic).
    pub fn form(&mut self, cross: &PairList, f: &Fields) {
        let n = f.x.len();
        for i in 0..n {
            let nearest = cross
                .range(i)
                .map(|k| cross.j[k] as usize)
                .map(|j| (j, (f.x[i] - f.x[j]).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            let Some((j, r)) = nearest else { continue };
            let d = super::contact_distance(f.m, f.rho, i, j);
            let key = (i.min(j) as u32, i.max(j) as u32);
            if r <= CONTACT_RANGE * d && self.known.insert(key) {
                self.bonds.push(Bond { i: key.0, j: key.1, r0: r, broken: false });
                self.count[i] += 1;
                self.count[j] += 1;
                self.counts.formed += 1;
                self.counts.active += 1;
            }
        }
    }

    /// Add bond forces to `dv_dt`; returns the power of the bond forces (W per metre of depth).
    pub fn accumulate(
        &self,
        zone: &CohesiveZone,
        f: &Fields,
        secant: Option<&Secant>,
        dv_dt: &mut [Vec2],
        fixed: &[bool],
    ) -> f64 {
        let mut power = 0.0;
        for b in self.bonds.iter().filter(|b| !b.broken) {
            let (i, j) = (b.i as usize, b.j as usize);
            let r_ij = f.x[i] - f.x[j];
            let r = r_ij.norm();
            if r <= 0.0 {
                continue;
            }
            let fraction = match secant {
                None => {
                    let delta = r - b.r0;
                    if delta > 0.0 && delta < zone.delta_c_m { 1.0 } else { 0.0 }
                }
                Some(s) => {
                    let x0 = s.x_start[i] - s.x_start[j];
                    let delta_start = x0.norm() - b.r0;
                    let delta_end = (x0 + (f.v[i] - f.v[j]) * s.dt).norm() - b.r0;
                    let change = clamp_opening(delta_end, zone.delta_c_m) - clamp_opening(delta_start, zone.delta_c_m);
                    if (delta_end - delta_start).abs() > 1e-6 * zone.delta_c_m {
                        change / (delta_end - delta_start)
                    } else if delta_start > 0.0 && delta_start < zone.delta_c_m {
                        1.0
                    } else {
                        0.0
                    }
                }
            };
            if fraction == 0.0 {
                continue;
            }
            let share_i = (f.m[i] / f.rho[i]).sqrt() / self.count[i] as f64;
            let share_j = (f.m[j] / f.rho[j]).sqrt() / self.count[j] as f64;
            let magnitude = fraction * zone.sigma0_pa * 0.5 * (share_i + share_j);
            // Pull i towards j and j towards i.
            let force_on_i = r_ij * (-magnitude / r);
            if !fixed[i] {
                dv_dt[i] += force_on_i / f.m[i];
            }
            if !fixed[j] {
                dv_dt[j] -= force_on_i / f.m[j];
            }
            power += force_on_i.dot(&(f.v[i] - f.v[j]));
        }
        power
    }

    /// Break every bond opened to δc or more (call after a step, on the new state).
    pub fn break_opened(&mut self, zone: &CohesiveZone, x: &[Vec2]) {
        for b in self.bonds.iter_mut().filter(|b| !b.broken) {
            let (i, j) = (b.i as usize, b.j as usize);
            if (x[i] - x[j]).norm() - b.r0 >= zone.delta_c_m {
                b.broken = true;
                self.count[i] -= 1;
                self.count[j] -= 1;
                self.counts.broken += 1;
                self.counts.active -= 1;
            }
        }
    }

    /// Largest opening rate dδ/dt (m/s) of an active bond that is open or opening (0 if none).
    pub fn max_opening_rate(&self, x: &[Vec2], v: &[Vec2]) -> f64 {
        self.bonds
            .iter()
            .filter(|b| !b.broken)
            .map(|b| {
                let (i, j) = (b.i as usize, b.j as usize);
                let r_ij = x[i] - x[j];
                let r = r_ij.norm();
                if r > 0.0 { (r_ij.dot(&(v[i] - v[j])) / r).max(0.0) } else { 0.0 }
            })
            .fold(0.0, f64::max)
    }

    /// Whether particle `i` has an active bond.
    pub fn is_bonded(&self, i: usize) -> bool {
        self.count[i] > 0
    }
}
