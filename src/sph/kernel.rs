//! Cubic B-spline kernel in 2D (Monaghan & Lattanzio 1985), support radius 2h.
//!
//! ```text
//! W(q) = σ (1 − 3/2 q² + 3/4 q³)   0 ≤ q < 1
//!      = σ (2 − q)³ / 4             1 ≤ q < 2
//!      = 0                          q ≥ 2,        q = r/h,  σ = 10 / (7π h²)
//! ```
//! The seed paper (Manap et al. 2011) prints the 3D constant 1/(π h³); a 2D code needs the 2D one,
//! which makes ∫ W dA = 1 over the plane. Always active.

use super::tensor::Vec2;
use serde::Serialize;

/// Cubic B-spline kernel for one smoothing length `h` (m).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct CubicSpline {
    /// Smoothing length h (m); the support radius is 2h.
    pub h: f64,
    #[serde(skip)]
    sigma: f64,
    #[serde(skip)]
    inv_h: f64,
}

impl CubicSpline {
    pub fn new(h: f64) -> Self {
        CubicSpline { h, sigma: 10.0 / (7.0 * std::f64::consts::PI * h * h), inv_h: 1.0 / h }
    }

    /// Support radius 2h (m).
    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// W(r) (1/m²).
    #[inline]
    pub fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q < 1.0 {
            self.sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            self.sigma * 0.25 * t * t * t
        } else {
            0.0
        }
    }

    /// dW/dr (1/m³); zero at r = 0 and beyond the support.
    #[inline]
    pub fn dw_dr(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q < 1.0 {
            self.sigma * self.inv_h * (-3.0 * q + 2.25 * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            -self.sigma * self.inv_h * 0.75 * t * t
        } else {
            0.0
        }
    }

    /// W and ∇_i W_ij for the separation `r_ij = x_i − x_j` (1/m², 1/m³).
    #[inline]
    pub fn w_and_grad(&self, r_ij: &Vec2) -> (f64, Vec2) {
        let r = r_ij.norm();
        if r <= 0.0 {
            return (self.w(0.0), Vec2::zeros());
        }
        (self.w(r), r_ij * (self.dw_dr(r) / r))
    }

    /// [`CubicSpline::w_and_grad`] without branches: every piece evaluated and the right one
    /// selected, with the same operations, so the same values (and a loop over pairs
    /// vectorises).
    #[inline(always)]
    pub fn w_and_grad_selected(&self, r_ij: Vec2) -> (f64, Vec2) {
        let r = r_ij.norm();
        let q = r * self.inv_h;
        let t = 2.0 - q;
        let w_in = self.sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
        let w_out = self.sigma * 0.25 * t * t * t;
        let d_in = self.sigma * self.inv_h * (-3.0 * q + 2.25 * q * q);
        let d_out = -self.sigma * self.inv_h * 0.75 * t * t;
        let (w, d) = if q < 1.0 {
            (w_in, d_in)
        } else if q < 2.0 {
            (w_out, d_out)
        } else {
            (0.0, 0.0)
        };
        let grad = r_ij * (d / r);
        if r <= 0.0 { (self.w(0.0), Vec2::zeros()) } else { (w, grad) }
    }
}
