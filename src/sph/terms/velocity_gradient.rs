//! Velocity gradient with first-order kernel-gradient correction (Randles & Libersky 1996;
//! Bonet & Lok 1999):
//! ```text
//! L_i = [ Σ_j V_j (v_j − v_i) ⊗ ∇_i W_ij ] · B_i⁻¹,    B_i = Σ_j V_j (x_j − x_i) ⊗ ∇_i W_ij,
//! ```
//! with V_j = m_j/ρ_j, summed over neighbours of the same body only (bodies meet through `contact`).
//! The correction makes L exact for linear velocity fields, including at free surfaces where the
//! support is cut. Where the support is cut so much that B_i is nearly singular in one direction
//! (a particle at the lip of a crack or the tip of a jet: eigenvalues of B 1.15 and 0.09 seen in
//! Al at 700 m/s, 28 cells), B⁻¹ amplifies that direction tenfold, and since momentum and energy
//! use the same operator the particle's e was pumped out into motion (e from 1.8e5 to −5.5e4 J/kg
//! in 50 steps). So B is regularised, B̃ = B + δ I with δ = max(0, λ_min − λ(B)), λ(B) the
//! smaller eigenvalue of its symmetric part and λ_min = 0.25: continuous in the positions, exact
//! wherever λ(B) ≥ 0.25 (every particle of an undisturbed lattice, corners included: 0.3–0.5),
//! and ‖B̃⁻¹‖ ≲ 4 elsewhere. The correction B_i⁻¹ is written out too, because the
//! momentum equation uses the same corrected gradient ∇̃_i W_ij = B_i⁻ᵀ ∇_i W_ij (see `momentum`):
//! one operator for density, stress, plastic work and energy. In an axisymmetric plan the sums
//! also run over the mirrored neighbours across the axis (`Neighbours::mirror`, j at (−x_j, y_j)
//! with (−v_x, v_y)), which complete the support of particles near the axis, and V_j = μ_j/ρ_j
//! with the areal mass μ; the hoop component v_r/r is `hoop`'s. Always active.

use super::hoop::PairWeight;
use crate::sph::neighbours::{PairKernel, PairList};
use crate::sph::tensor::{Mat2, Vec2, mirror_vec};
use rayon::prelude::*;

/// Smallest eigenvalue λ_min of the symmetric part of B kept unregularised.
const MIN_EIGENVALUE: f64 = 0.25;

/// Write the corrected velocity gradient of every particle into `l` (1/s) and its correction
/// matrix B_i⁻¹ (identity where the correction is not applied) into `b_inv`. `volume` holds each
/// particle's V_j = m_j/ρ_j (m³ per m of depth in plane strain; with the areal mass in RZ),
/// computed once per stage rather than once per pair.
#[allow(clippy::too_many_arguments)]
pub fn compute<W: PairWeight>(
    weight: &W,
    list: &PairList,
    kern: &PairKernel,
    x: &[Vec2],
    v: &[Vec2],
    volume: &[f64],
    mirror: Option<(&PairList, &PairKernel)>,
    l: &mut [Mat2],
    b_inv: &mut [Mat2],
) {
    l.par_iter_mut().zip(b_inv.par_iter_mut()).enumerate().for_each(|(i, (l_i, b_inv_i))| {
        let mut grad_v = Mat2::zeros();
        let mut b = Mat2::zeros();
        for k in list.range(i) {
            let j = list.j()[k] as usize;
            let vol = volume[j] * weight.weight(i, j);
            let g = kern.grad_w[k];
            grad_v += ((v[j] - v[i]) * vol) * g.transpose();
            b += ((x[j] - x[i]) * vol) * g.transpose();
        }
        if let Some((ml, mk)) = mirror {
            for k in ml.range(i) {
                let j = ml.j()[k] as usize;
                let vol = volume[j] * weight.mirrored(i, j);
                let g = mk.grad_w[k];
                grad_v += ((mirror_vec(v[j]) - v[i]) * vol) * g.transpose();
                b += ((mirror_vec(x[j]) - x[i]) * vol) * g.transpose();
            }
        }
        let (sxx, syy, sxy) = (b[(0, 0)], b[(1, 1)], 0.5 * (b[(0, 1)] + b[(1, 0)]));
        let smallest = 0.5 * (sxx + syy) - (0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy).sqrt();
        let b = b + Mat2::identity() * (MIN_EIGENVALUE - smallest).max(0.0);
        *b_inv_i = b.try_inverse().unwrap_or_else(Mat2::identity);
        *l_i = grad_v * *b_inv_i;
    });
}
