//! Bodies on a square lattice (discs and rectangles), and discs on concentric rings.
//!
//! On the square lattice particles sit at the centres of lattice cells of side Δp, so a body's
//! boundary lies Δp/2 outside its outermost particles and every particle carries the area Δp². On
//! rings ([`disc_shells`]) each particle carries its ring's share of the annulus, about Δp².

use crate::sph::plan::Lattice;
use crate::sph::tensor::Vec2;

/// Disc of diameter `d` (m) centred at `centre`, `n` cells across (Δp = d/n): the cells whose
/// centre lies inside the circle.
pub fn disc(centre: Vec2, d: f64, n: usize) -> Lattice {
    let dp = d / n as f64;
    let r = 0.5 * d;
    let mut positions = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let offset = Vec2::new((i as f64 + 0.5) * dp - r, (j as f64 + 0.5) * dp - r);
            if offset.norm() < r {
                positions.push(centre + offset);
            }
        }
    }
    let fixed = vec![false; positions.len()];
    Lattice { positions, fixed, areas_m2: None }
}

/// Disc of diameter `d` (m) centred at `centre` on concentric rings, `n` (even) rings' widths
/// across (Δp = d/n): ring k at radius ρ_k = d/2 − (k + ½) Δp, k = 0 … n/2 − 1, carries the
/// even number n_k nearest to 2π ρ_k / Δp of particles at angles (m + ½) 2π / n_k from the +y
/// axis, each with the cell area 2π ρ_k Δp / n_k (≈ Δp²; the rings' areas sum to π d²/4 exactly).
/// The boundary is the circle of radius d/2 − Δp/2 through the outer ring: smooth, where the
/// square lattice's [`disc`] is a staircase whose lowest step is a flat facet about √(d Δp) wide.
/// n_k even puts no particle on the axis x = 0 and makes the rings symmetric about it, so the
/// half x > 0 is the same body in RZ.
pub fn disc_shells(centre: Vec2, d: f64, n: usize) -> Lattice {
    let dp = d / n as f64;
    let (mut positions, mut areas) = (Vec::new(), Vec::new());
    for k in 0..n / 2 {
        let rho = 0.5 * d - (k as f64 + 0.5) * dp;
        let circumference = 2.0 * std::f64::consts::PI * rho;
        let count = (2.0 * (0.5 * circumference / dp).round()).max(2.0) as usize;
        let area = circumference * dp / count as f64;
        for m in 0..count {
            let theta = (m as f64 + 0.5) * 2.0 * std::f64::consts::PI / count as f64;
            positions.push(centre + Vec2::new(rho * theta.sin(), rho * theta.cos()));
            areas.push(area);
        }
    }
    let fixed = vec![false; positions.len()];
    Lattice { positions, fixed, areas_m2: Some(areas) }
}

/// Rectangle of `nx` × `ny` cells of side `dp` (m) with its lower-left corner at `corner`; the
/// lowest `fixed_rows` rows are fixed.
pub fn rectangle(corner: Vec2, nx: usize, ny: usize, dp: f64, fixed_rows: usize) -> Lattice {
    let mut positions = Vec::with_capacity(nx * ny);
    let mut fixed = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            positions.push(corner + Vec2::new((i as f64 + 0.5) * dp, (j as f64 + 0.5) * dp));
            fixed.push(j < fixed_rows);
        }
    }
    Lattice { positions, fixed, areas_m2: None }
}
