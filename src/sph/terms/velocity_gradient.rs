//! Velocity gradient with first-order kernel-gradient correction (Randles & Libersky 1996;
//! Bonet & Lok 1999):
//! ```text
//! L_i = [ Σ_j V_j (v_j − v_i) ⊗ ∇_i W_ij ] · B_i⁻¹,    B_i = Σ_j V_j (x_j − x_i) ⊗ ∇_i W_ij,
//! ```
//! with V_j = m_j/ρ_j, summed over neighbours of the same body only (bodies meet through `contact`).
//! The correction makes L exact for linear velocity fields, including at free surfaces where the
//! support is cut; where B_i is close to singular (|det B| < 0.1, a particle with almost no
//! neighbours) the uncorrected sum is used. The correction B_i⁻¹ is written out too, because the
//! momentum equation uses the same corrected gradient ∇̃_i W_ij = B_i⁻ᵀ ∇_i W_ij (see `momentum`):
//! one operator for density, stress, plastic work and energy. Always active.

use crate::sph::neighbours::{PairKernel, PairList};
use crate::sph::tensor::{Mat2, Vec2};
use rayon::prelude::*;

/// Smallest |det B| for which the correction is applied.
const MIN_DET: f64 = 0.1;

/// Write the corrected velocity gradient of every particle into `l` (1/s) and its correction
/// matrix B_i⁻¹ (identity where the correction is not applied) into `b_inv`.
#[allow(clippy::too_many_arguments)]
pub fn compute(
    list: &PairList,
    kern: &PairKernel,
    x: &[Vec2],
    v: &[Vec2],
    m: &[f64],
    rho: &[f64],
    l: &mut [Mat2],
    b_inv: &mut [Mat2],
) {
    l.par_iter_mut().zip(b_inv.par_iter_mut()).enumerate().for_each(|(i, (l_i, b_inv_i))| {
        let mut grad_v = Mat2::zeros();
        let mut b = Mat2::zeros();
        for k in list.range(i) {
            let j = list.j[k] as usize;
            let vol = m[j] / rho[j];
            let g = kern.grad_w[k];
            grad_v += ((v[j] - v[i]) * vol) * g.transpose();
            b += ((x[j] - x[i]) * vol) * g.transpose();
        }
        *b_inv_i = match b.try_inverse() {
            Some(b_inv) if b.determinant().abs() >= MIN_DET => b_inv,
            _ => Mat2::identity(),
        };
        *l_i = grad_v * *b_inv_i;
    });
}
