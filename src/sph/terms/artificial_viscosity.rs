//! Monaghan artificial viscosity (Monaghan & Gingold 1983; Monaghan 1992, eq. 4.1):
//! ```text
//! Π_ij = (−α c̄_ij μ_ij + β μ_ij²) / ρ̄_ij   if v_ij · r_ij < 0, else 0,
//! μ_ij = h v_ij · r_ij / (r_ij² + η² h²)
//! ```
//! It enters the momentum and energy sums like a pressure, Π_ij I, spreads shocks over a few
//! particles and turns their jump into heat. The dissipated power ½ Σ_ij m_i m_j Π_ij v_ij·∇W is
//! reported separately in the energy budget. Active when the plan has `artificial_viscosity`;
//! otherwise the momentum loop is instantiated with [`Off`] and the term compiles away.

use crate::sph::plan::ArtificialViscosity;
use crate::sph::tensor::Vec2;

/// A viscous pair pressure Π_ij (m²/s², i.e. Pa per (kg/m³)²·kg/m³).
pub trait PairViscosity: Sync {
    /// Π_ij for separation `r_ij`, relative velocity `v_ij`, mean sound speed and density.
    #[inline(always)]
    fn pi(&self, r_ij: &Vec2, v_ij: &Vec2, c_mean: f64, rho_mean: f64) -> f64 {
        self.pi_of(v_ij.dot(r_ij), r_ij.norm_squared(), c_mean, rho_mean)
    }
    /// Π_ij from v_ij·r_ij (m²/s) and r_ij² (m²), without branches (the lanes of the momentum
    /// loop evaluate it on a block of pairs at once; `pi` is this).
    fn pi_of(&self, vr: f64, r_sq: f64, c_mean: f64, rho_mean: f64) -> f64;
}

/// No viscosity: the zero-sized instantiation.
pub struct Off;

impl PairViscosity for Off {
    #[inline(always)]
    fn pi_of(&self, _: f64, _: f64, _: f64, _: f64) -> f64 {
        0.0
    }
}

/// Monaghan's viscosity with smoothing length `h` (m).
pub struct Monaghan {
    pub alpha: f64,
    pub beta: f64,
    pub h: f64,
    pub eta2_h2: f64,
}

impl Monaghan {
    pub fn new(av: &ArtificialViscosity, h: f64) -> Self {
        Monaghan { alpha: av.alpha, beta: av.beta, h, eta2_h2: av.eta_sq * h * h }
    }
}

impl PairViscosity for Monaghan {
    #[inline(always)]
    fn pi_of(&self, vr: f64, r_sq: f64, c_mean: f64, rho_mean: f64) -> f64 {
        let mu = self.h * vr / (r_sq + self.eta2_h2);
        let pi = (-self.alpha * c_mean * mu + self.beta * mu * mu) / rho_mean;
        if vr >= 0.0 { 0.0 } else { pi }
    }
}
