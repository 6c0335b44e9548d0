//! Kernel-averaged (Shepard) pressure of each body, the pressure the surface-impulse activation
//! reads (`ActivationMeasure::SurfaceImpulse`):
//! ```text
//! p̃_i = (V_i p_i W(0) + Σ_j V_j p_j W_ij) / (V_i W(0) + Σ_j V_j W_ij),   V = m/ρ
//! ```
//! over same-body neighbours (Shepard 1968's normalised interpolation; m the areal mass μ in RZ,
//! so the average is taken over the meridional plane, without the mirrored neighbours across the
//! axis: normalised, a one-sided support still gives a weighted mean). Why: the contact penalty
//! loads the stair-stepped surface of a lattice-cut sphere unevenly, so the EOS pressure of the
//! surface particles alternates from one to the next. Measured (Al on AISI 304, RZ, 28 cells,
//! 400 m/s, 8 ns after first contact): touching surface particles at r = 3.6, 5.5, 7.3 µm carried
//! 2.2, 2.4, 3.7 GPa and those between them, at 4.5 and 6.5 µm, 0.03 and −0.14 GPa; the impulse
//! a point takes then depends on which step of the staircase it sits on, which changes with the
//! resolution. The average over the kernel support (2h) flattens the particle-to-particle part
//! of such a pattern (a checkerboard to within 15 % of its mean, tested) and tends to the
//! continuum pressure as h → 0; it does not remove the part on the scale of the steps, which are
//! wider than the kernel (the first is about √(R Δp) wide: 4 Δp at 36 cells), so the studies that
//! gate on the surface impulse lay the sphere on rings (`scene::geometry::disc_shells`). Active
//! only under that activation measure, once per step, with the kernel values and pressures of the
//! step's last rate evaluation.

use crate::sph::neighbours::{PairKernel, PairList};
use rayon::prelude::*;

/// Write p̃ (Pa) of every particle into `out`: `p` the EOS pressures, `m` the masses of the pair
/// sums (areal in RZ), `rho` the densities, `w0` = W(0) (1/m²).
pub fn compute(list: &PairList, kern: &PairKernel, p: &[f64], m: &[f64], rho: &[f64], w0: f64, out: &mut [f64]) {
    out.par_iter_mut().enumerate().for_each(|(i, out)| {
        let self_weight = m[i] / rho[i] * w0;
        let (mut num, mut den) = (self_weight * p[i], self_weight);
        for k in list.range(i) {
            let j = list.j()[k] as usize;
            let weight = m[j] / rho[j] * kern.w[k];
            num += weight * p[j];
            den += weight;
        }
        *out = num / den;
    });
}
