//! The average of a bond-activation field over a layer of fixed physical size, or along the
//! interface over a fixed length (`[contact.cohesive_zone.activation] average_radius_m`).
//!
//! ```text
//! m̄_i = Σ_j w_ij μ_j m_j / Σ_j w_ij μ_j,   w_ij = (1 − |x_i − x_j|²/L²)²  for |x_i − x_j| < L
//! ```
//! over the particles j of i's own body (i included, w_ii = 1), μ the mass of the pair sums
//! (areal in RZ: the meridional plane's own measure), L the radius. Active only when the
//! activation names a radius, and evaluated only at the particles of bonds still gaining strength
//! (the field elsewhere is returned as it is).
//!
//! Why: the temperature (or plastic strain) of one particle at the interface is a point value of
//! a field whose gradient there is set by the resolution. Heat made by the shear at the interface
//! spreads over the thermal diffusion length √(α t) ≈ 1.4 µm in 20 ns in aluminium (α ≈ 1e-4 m²/s),
//! about the kernel support 2h at 36–52 particles per diameter, so the interface point's
//! temperature, and the area above a threshold, keep moving with resolution there (session 25,
//! `reports/al-steel-window-balsara-rz-calibrated/interface_measures.csv`). A mean over a disc
//! moves less: on the same runs (no bonds, up to 20 ns after contact, post-processed with ring
//! weights) the largest 2 µm mean along the interface is 578 / 573 / 578 / 569 / 565 K at 28 /
//! 36 / 44 / 52 / 60 cells at 505 m/s, where the largest point temperature rises from 647 to
//! 708 K. It is not converged either (session 26, studies/README.md, "A 1 µm layer"): at 455 m/s
//! the 2 and 3 µm means fall by 8–9 K from 44 to 52 cells and the 1 µm mean by 6 K (14 K at
//! 505 m/s) from 52 to 60, as the metal under the interface cools with resolution, and a
//! temperature gate's v_cr moves with them. The smooth
//! weight (zero with zero slope at L) keeps the mean continuous as particles cross the disc's
//! edge.
//!
//! Along the interface (the surface and contact impulses, session 30). Those two are fields of
//! the interface's points, not of the bulk, so a disc mean over every particle would dilute them
//! by the share of interface particles in the disc, a share that falls as Δp/L. Their mean runs
//! over the particles of the same side that have been at the interface, weighted by each one's
//! length of interface (its lattice spacing) instead of its mass:
//! ```text
//! Ī_i = Σ_{j at the interface} w_ij ℓ_j I_j / Σ_{j at the interface} w_ij ℓ_j
//! ```
//! Why: near v_cr a deposit is held by two or three bonds at the edge of the pressed zone, each
//! reading the impulse of its own pair, whose peak sharpens with resolution, so the lower end
//! moved by 7 % from 44 to 52 cells (studies/README.md, session 28). A mean over a fixed length
//! of the interface lets no single ring pair decide: every bond within L of a point reads
//! nearly the same value, and the bonded length is set by where the mean crosses the threshold.
//!
//! Summed as m_i + Σ_j w_ij μ_j (m_j − m_i) / Σ_j w_ij μ_j (the same mean), so that a layer
//! holding only the particle returns its value exactly.
//!
//! Cost: a sort by cells of size L of the particles in the box around the asked ones (widened by
//! L) once per call, then the 3 × 3 cells around each asked particle. The sums run in a fixed
//! order (cells, then particle index), so the result does not depend on the thread count.

use crate::sph::tensor::Vec2;

/// `field` with its value at each particle of `at` replaced by its mean over the particles of its
/// own body (`body`) within `radius_m` (m) of it, weighted by the smooth bump w and by `mass`
/// (kg, or kg/m per radian in RZ). `x` positions (m). `at` may hold a particle more than once.
pub fn layer_average(x: &[Vec2], body: &[u32], mass: &[f64], field: &[f64], radius_m: f64, at: &[usize]) -> Vec<f64> {
    average_where(x, body, mass, field, radius_m, at, |_| true)
}

/// `field` with its value at each particle of `at` replaced by its mean along the interface:
/// over the particles of its own body within `radius_m` (m) of it that have been at the interface
/// (`seen`; the particle itself always counts), weighted by the smooth bump w and by each one's
/// length of interface `length_m` (m, its lattice spacing: a length along the meridian in RZ, so
/// the mean is over the interface curve, not over the ring areas it sweeps). What the two
/// interface impulses read when the activation names a radius (see the module header).
pub fn interface_average(
    x: &[Vec2],
    body: &[u32],
    length_m: &[f64],
    field: &[f64],
    seen: &[bool],
    radius_m: f64,
    at: &[usize],
) -> Vec<f64> {
    average_where(x, body, length_m, field, radius_m, at, |j| seen[j])
}

/// The weighted bump mean of `field` at the particles of `at` over the particles j of their own
/// body within `radius_m` for which `counts(j)` holds (the particle itself always counts).
fn average_where(
    x: &[Vec2],
    body: &[u32],
    weight: &[f64],
    field: &[f64],
    radius_m: f64,
    at: &[usize],
    counts: impl Fn(usize) -> bool,
) -> Vec<f64> {
    let mut out = field.to_vec();
    if at.is_empty() {
        return out;
    }
    let cell = |p: &Vec2| ((p.x / radius_m).floor() as i64, (p.y / radius_m).floor() as i64);
    // Only the particles inside the box around the asked ones, widened by L, can count.
    let (mut lo, mut hi) = (x[at[0]], x[at[0]]);
    for &i in at {
        lo = lo.inf(&x[i]);
        hi = hi.sup(&x[i]);
    }
    let (lo, hi) = (lo.add_scalar(-radius_m), hi.add_scalar(radius_m));
    let mut order: Vec<(i64, i64, usize)> = (x.iter().enumerate())
        .filter(|(_, p)| p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y)
        .map(|(j, p)| (cell(p).0, cell(p).1, j))
        .collect();
    order.sort_unstable();
    let r2 = radius_m * radius_m;
    for &i in at {
        let (cx, cy) = cell(&x[i]);
        let (mut num, mut den) = (0.0, 0.0);
        for dx in -1..=1 {
            let lo = order.partition_point(|&(a, b, _)| (a, b) < (cx + dx, cy - 1));
            let hi = order.partition_point(|&(a, b, _)| (a, b) <= (cx + dx, cy + 1));
            for &(_, _, j) in &order[lo..hi] {
                let d2 = (x[i] - x[j]).norm_squared();
                if body[j] != body[i] || d2 >= r2 || !(j == i || counts(j)) {
                    continue;
                }
                let u = 1.0 - d2 / r2;
                let w = u * u * weight[j];
                num += w * (field[j] - field[i]);
                den += w;
            }
        }
        // Summed as deviations from the particle's own value, so that a layer holding only the
        // particle returns that value exactly (w_ii (m_i − m_i) = 0), not to within an ulp.
        out[i] = field[i] + num / den;
    }
    out
}
