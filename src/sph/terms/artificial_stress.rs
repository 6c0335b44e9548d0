//! Artificial stress against the tensile instability (Monaghan 2000; Gray, Monaghan & Swift 2001,
//! §4), acting only where particles clump:
//! ```text
//! R_i' = −ε σ_i' / ρ_i²  for each principal stress σ_i' > 0 (tension), else 0; R_i = rotate back,
//! momentum pair term gains (R_i + R_j) F_ij,
//! F_ij = (W(r_ij) / W̄_ij)^n − 1  where W(r_ij) > W̄_ij (the pair has clumped), else 0
//! W̄_ij = (W(κ d_i) + W(κ d_j)) / 2,   d_i = √(m_i/ρ_i) (the current spacing),  κ = 0.75
//! ```
//! with ε ≈ 0.3 and n = 4 (Gray et al.). Gray et al.'s f^n = (W(r)/W(Δp))^n is ≈ 1 for every
//! nearest neighbour of an undisturbed lattice, so the repulsion acted on every particle in
//! tension (96 % of them in a 300 m/s Al impact) and changed the restitution by 70 % between
//! ε = 0 and 0.3. Subtracting the threshold value and measuring from the current spacing makes the
//! term vanish on the unclumped lattice at any compression, continuously, and grow only as a pair
//! closes in under tension, which is where the instability acts. The threshold κ = 0.75 lies
//! below the nearest-neighbour distance of a lattice sheared as in a jet (with κ = 1 the term
//! still acted throughout the jetting rim of Al at 700 m/s, put 3.6 % of KE0 into motion and moved
//! the restitution by 15 % at 16 cells) and above the pairs of the instability (0.4–0.5 d).
//! Measured at 700 m/s, 16 cells: restitution 0.0319 against 0.0351 without the term (9 %, the
//! test `restitution_is_insensitive_to_the_artificial_stress` bounds it at 10 %). Its pair work is kept out of e, in its own ledger (see `momentum`), so
//! the budget stays closed and shows what the term did. Same-body pairs only: across bodies no
//! tension is carried at all. Active when the plan has `artificial_stress`; otherwise the momentum
//! loop is instantiated with [`Off`].
//!
//! Diagnostic: `max_tensile_fraction` in the run counters is the largest fraction of particles in
//! principal tension in a stage (those on which the term can act if they clump).

use crate::sph::kernel::CubicSpline;
use crate::sph::tensor::Sym2;
use rayon::prelude::*;

/// Pairs closer than this fraction κ of their current spacing count as clumped.
pub const CLUMPED: f64 = 0.75;

/// A tensile-instability correction for one body's same-body pairs.
pub trait TensileCorrection: Sync {
    /// The artificial-stress term (R_i + R_j) F_ij for kernel value `w_ij` (the units of σ/ρ²).
    fn term(&self, i: usize, j: usize, w_ij: f64) -> Sym2;
    /// The same with j taken at its mirror image across the axis (R_j mirrored).
    fn term_mirrored(&self, i: usize, j: usize, w_ij: f64) -> Sym2;
}

/// No correction: the zero-sized instantiation.
pub struct Off;

impl TensileCorrection for Off {
    #[inline(always)]
    fn term(&self, _: usize, _: usize, _: f64) -> Sym2 {
        Sym2::ZERO
    }
    #[inline(always)]
    fn term_mirrored(&self, _: usize, _: usize, _: f64) -> Sym2 {
        Sym2::ZERO
    }
}

/// Monaghan–Gray artificial stress with per-particle `r` and W(d_i) at the current spacing.
pub struct Monaghan<'a> {
    pub r: &'a [Sym2],
    pub w_spacing: &'a [f64],
    pub exponent: i32,
}

impl TensileCorrection for Monaghan<'_> {
    #[inline(always)]
    fn term(&self, i: usize, j: usize, w_ij: f64) -> Sym2 {
        let ratio = 2.0 * w_ij / (self.w_spacing[i] + self.w_spacing[j]);
        if ratio <= 1.0 || (self.r[i] == Sym2::ZERO && self.r[j] == Sym2::ZERO) {
            return Sym2::ZERO;
        }
        (self.r[i] + self.r[j]) * (ratio.powi(self.exponent) - 1.0)
    }
    #[inline(always)]
    fn term_mirrored(&self, i: usize, j: usize, w_ij: f64) -> Sym2 {
        let ratio = 2.0 * w_ij / (self.w_spacing[i] + self.w_spacing[j]);
        if ratio <= 1.0 || (self.r[i] == Sym2::ZERO && self.r[j] == Sym2::ZERO) {
            return Sym2::ZERO;
        }
        (self.r[i] + crate::sph::tensor::mirror_sym(self.r[j])) * (ratio.powi(self.exponent) - 1.0)
    }
}

/// Per-particle artificial stress R_i from total stress σ = −p I + s (written into `r`) and the
/// kernel value at the current spacing √(m_i/ρ_i) (into `w_spacing`).
#[allow(clippy::too_many_arguments)]
pub fn compute(
    epsilon: f64,
    kernel: &CubicSpline,
    p: &[f64],
    s: &[Sym2],
    m: &[f64],
    rho: &[f64],
    r: &mut [Sym2],
    w_spacing: &mut [f64],
) {
    r.par_iter_mut().zip(w_spacing.par_iter_mut()).enumerate().for_each(|(i, (r_i, w_i))| {
        let sigma = s[i] + Sym2::iso(-p[i]);
        let (a, b, theta) = sigma.principal();
        let scale = -epsilon / (rho[i] * rho[i]);
        let ra = if a > 0.0 { scale * a } else { 0.0 };
        let rb = if b > 0.0 { scale * b } else { 0.0 };
        *r_i = if ra == 0.0 && rb == 0.0 { Sym2::ZERO } else { Sym2::from_principal(ra, rb, theta) };
        *w_i = kernel.w(CLUMPED * (m[i] / rho[i]).sqrt());
    });
}
