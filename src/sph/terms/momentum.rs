//! Momentum and energy equations within one body, with the corrected kernel gradient of
//! `velocity_gradient` in both (Bonet & Lok 1999, the variationally consistent pair of the
//! corrected gradient):
//! ```text
//! dv_i/dt = (1/ρ_i) Σ_j V_j (σ_i B_i⁻ᵀ + σ_j B_j⁻ᵀ) ∇_i W_ij  +  Σ_j m_j P_ij ∇_i W_ij
//! de_i/dt = σ_i : L_i / ρ_i                                   −  ½ Σ_j m_j v_ij · P_ij ∇_i W_ij
//! L_i     = Σ_j V_j (v_j − v_i) ⊗ B_i⁻ᵀ ∇_i W_ij,   V_j = m_j/ρ_j,   σ = −p I + s
//! P_ij    = −Π_ij I + (R_i + R_j) F_ij                 (viscosity, artificial stress: pair terms)
//! ```
//! The stress part is the one momentum equation whose power is exactly −Σ m_i σ_i:L_i/ρ_i, so the
//! energy equation uses the same velocity gradient as density (`continuity`), the stress rate and
//! the plastic return: Σ (m_i v_i·dv_i/dt + m_i de_i/dt) = 0 term by term (swap i and j in the
//! double sum; ∇_i W_ij = −∇_j W_ji). It conserves linear momentum to round-off (antisymmetric in
//! i, j). Without the correction (B = I) it is the ρ_i ρ_j form σ_i + σ_j. The pair terms P_ij are
//! symmetric and split their work evenly (Monaghan 1992); the viscous part is heat, added to e.
//! The artificial-stress part is not physical work on the material, so it does not enter e: its
//! share ½ Σ_j m_j v_ij·(R_i + R_j) F_ij ∇W goes to its own ledger (booked into e it drained
//! 2.6 % of KE0 from e in Al at 700 m/s, 10 cells, and left e below the dissipation it holds).
//! Same-body pairs only; bodies interact through `contact`. In an axisymmetric plan m_j is the
//! areal mass μ_j times the ring ratio r̄_ij/r_i (`hoop::Rings`, which keeps the pair terms
//! symmetric and the energy balance exact), the mirrored neighbours across the axis enter the
//! same sums with j's velocity and stress mirrored (`tensor::mirror_*`), and the hoop stress is
//! `hoop`'s. Always active.

use super::artificial_stress::TensileCorrection;
use super::artificial_viscosity::PairViscosity;
use super::hoop::PairWeight;
use crate::sph::neighbours::{PairKernel, PairList};
use crate::sph::tensor::{Mat2, Sym2, Vec2, mirror_mat, mirror_vec};
use rayon::prelude::*;

/// Read-only particle fields the pair loop needs.
pub struct Fields<'a> {
    pub x: &'a [Vec2],
    pub v: &'a [Vec2],
    pub m: &'a [f64],
    pub rho: &'a [f64],
    pub c: &'a [f64],
    /// σ_i B_i⁻ᵀ per particle (Pa): the stress acting through the corrected gradient.
    pub corrected_stress: &'a [Mat2],
    /// Stress power σ_i : L_i / ρ_i per particle (W/kg).
    pub stress_power: &'a [f64],
}

/// Outputs of the pair loop for a range of particles.
pub struct Rates<'a> {
    pub dv_dt: &'a mut [Vec2],
    pub de_dt: &'a mut [f64],
    /// Viscous heating ½ Σ_j m_j Π_ij v_ij·∇W (W/kg), part of de_dt.
    pub av_heating: &'a mut [f64],
    /// Power absorbed by the artificial-stress pair forces, −½ Σ_j m_j v_ij·(R_i + R_j) F_ij ∇W
    /// (W/kg; not part of de_dt); present when the term is on.
    pub tensile_power: Option<&'a mut [f64]>,
}

/// Accumulate the same-body momentum and energy rates of the particles `first..first + len`.
pub fn compute<V: PairViscosity, T: TensileCorrection, W: PairWeight>(
    weight: &W,
    first: usize,
    list: &PairList,
    kern: &PairKernel,
    f: &Fields,
    visc: &V,
    tensile: &T,
    mirror: Option<(&PairList, &PairKernel)>,
    out: Rates,
) {
    let pair_sums = |local: usize| {
        let i = first + local;
        let (mut stress, mut acc, mut power, mut av, mut tp) = (Vec2::zeros(), Vec2::zeros(), 0.0, 0.0, 0.0);
        let s_i = f.corrected_stress[i];
        // One pair (i, j) with j's position, velocity and corrected stress as i sees them (its
        // mirror image for the mirrored pairs) and the artificial-stress term of the pair.
        let mut pair = |j: usize, g: Vec2, x_j: Vec2, v_j: Vec2, cs_j: Mat2, tensile_term: Sym2| {
            let m_j = f.m[j] * weight.weight(i, j);
            stress += (s_i + cs_j) * (g * (m_j / f.rho[j]));
            let r_ij = f.x[i] - x_j;
            let v_ij = f.v[i] - v_j;
            let pi = visc.pi(&r_ij, &v_ij, 0.5 * (f.c[i] + f.c[j]), 0.5 * (f.rho[i] + f.rho[j]));
            let tg = tensile_term.dot(&g);
            acc += (tg - g * pi) * m_j;
            let visc_power = 0.5 * m_j * pi * v_ij.dot(&g);
            power += visc_power;
            av += visc_power;
            tp -= 0.5 * m_j * v_ij.dot(&tg);
        };
        for k in list.range(i) {
            let j = list.j[k] as usize;
            pair(j, kern.grad_w[k], f.x[j], f.v[j], f.corrected_stress[j], tensile.term(i, j, kern.w[k]));
        }
        if let Some((ml, mk)) = mirror {
            for k in ml.range(i) {
                let j = ml.j[k] as usize;
                let (x_j, v_j, cs_j) = (mirror_vec(f.x[j]), mirror_vec(f.v[j]), mirror_mat(f.corrected_stress[j]));
                pair(j, mk.grad_w[k], x_j, v_j, cs_j, tensile.term_mirrored(i, j, mk.w[k]));
            }
        }
        (stress / f.rho[i] + acc, f.stress_power[i] + power, av, tp)
    };
    let Rates { dv_dt, de_dt, av_heating, tensile_power } = out;
    let rows = dv_dt.par_iter_mut().zip(de_dt.par_iter_mut()).zip(av_heating.par_iter_mut()).enumerate();
    match tensile_power {
        Some(t) => rows.zip(t.par_iter_mut()).for_each(|((local, ((dv, de), heat)), tp)| {
            (*dv, *de, *heat, *tp) = pair_sums(local);
        }),
        None => rows.for_each(|(local, ((dv, de), heat))| {
            (*dv, *de, *heat, _) = pair_sums(local);
        }),
    }
}
