//! Heat conduction (Cleary & Monaghan 1999, eq. 8; Brookshaw's second-derivative form):
//! ```text
//! ρ_i c_p,i dT_i/dt = Σ_j (m_j/ρ_j) (4 k_i k_j / (k_i + k_j)) (T_i − T_j) r_ij·∇_i W_ij / (r_ij² + η² h²)
//! ```
//! over same-body pairs and, across bodies, over touching pairs only (r_ij below the pair's lattice
//! spacing, the range of the contact penalty): heat crosses where the bodies touch, not a gap of
//! up to 2h, so a rebounded particle stops exchanging heat once it has lifted off. The harmonic mean of k keeps the
//! flux continuous across a jump in conductivity. The pair sum is antisymmetric in (i, j) up to
//! the prefactor, so Σ m_i c_p,i T_i is conserved. In an axisymmetric plan m_j is the areal mass
//! times the ring ratio (`hoop::Rings`; the weighted sum then carries the (k/r) ∂T/∂r term and
//! conserves Σ m c_p T), and the mirrored neighbours across the axis enter the sum (`image`).
//! A particle failed in tension (either failure model of `plan::SpallModel`) conducts no heat: it stands for
//! debris whose contacts are the voids that failed it, and its smeared density, falling without
//! bound, would make the explicit sum unstable (the pair term grows as 1/(ρ_i ρ_j)); a pair with
//! a failed side is skipped, so the sum stays antisymmetric. Active when the plan's `thermal.conduction` is on; otherwise no pass runs and no
//! conductivity array exists.

use super::hoop::PairWeight;
use crate::sph::lanes::{BLOCK, Isa};
use crate::sph::neighbours::{PairKernel, PairList};
use crate::sph::tensor::Vec2;
use rayon::prelude::*;

/// Per-particle thermal constants, allocated only when conduction runs.
#[derive(Clone, Debug)]
pub struct Conductivity {
    /// k (W/(m K)).
    pub k: Vec<f64>,
    /// c_p (J/(kg K)).
    pub c_p: Vec<f64>,
    /// The pair conductivity of a particle with a neighbour of its own body, [`pair_conductivity`]
    /// (k_i, k_i) (W/(m K)): the same-body sums read it instead of forming it (a division) per
    /// pair.
    pub k_same_body: Vec<f64>,
}

impl Conductivity {
    /// Constants of particles with conductivities `k` and specific heats `c_p`.
    pub fn new(k: Vec<f64>, c_p: Vec<f64>) -> Self {
        let k_same_body = k.iter().map(|&k| pair_conductivity(k, k)).collect();
        Conductivity { k, c_p, k_same_body }
    }
}

/// The harmonic-mean pair conductivity 4 k_i k_j / (k_i + k_j) (W/(m K)); 0 between two
/// insulators.
#[inline(always)]
pub fn pair_conductivity(k_i: f64, k_j: f64) -> f64 {
    let k_sum = k_i + k_j;
    if k_sum > 0.0 { 4.0 * k_i * k_j / k_sum } else { 0.0 }
}

/// Singularity guard η² in units of h².
const ETA_SQ: f64 = 0.01;

/// The pair term V_j k_ij (T_i − T_j) r_ij·∇_i W_ij / (r_ij² + η²h²) (W K/m⁴ before the
/// 1/(ρ_i c_p,i)), written per component so that a block of pairs vectorises; the plain loop
/// and the lanes both use it, so their sums agree bit for bit.
#[inline(always)]
fn pair_term(vol_j: f64, k_ij: f64, dt_ij: f64, r_ij: Vec2, g: Vec2, eta2: f64) -> f64 {
    let (rx, ry) = (r_ij.x, r_ij.y);
    vol_j * k_ij * dt_ij * (rx * g.x + ry * g.y) / ((rx * rx + ry * ry) + eta2)
}

/// Add the conduction rate of every particle to `dtemp_dt` (K/s) over the same-body pair list,
/// in vector lanes (`sph::lanes`): each particle's pairs are taken in blocks, the pair term is
/// evaluated over the block in one loop the compiler vectorises (the division with it), and the
/// terms are then summed one by one in pair order, skipping pairs with a failed neighbour, so
/// the rate is that of the plain pair loop of [`accumulate`] bit for bit. `volume` is m_j/ρ_j
/// per particle (read in place of the pair's own quotient when the weight is 1).
#[allow(clippy::too_many_arguments)]
pub fn accumulate_same_body<W: PairWeight>(
    weight: &W,
    list: &PairList,
    kern: &PairKernel,
    x: &[Vec2],
    (m, rho, volume): (&[f64], &[f64], &[f64]),
    (temperature, failed): (&[f64], Option<&[bool]>),
    cond: &Conductivity,
    h: f64,
    dtemp_dt: &mut [f64],
) {
    let isa = Isa::detect();
    // What the unchecked reads of `SameBody::sum` rely on.
    let n = x.len();
    assert!(kern.grad_w.len() == list.len(), "kernel values of another list");
    assert!(list.indices_below(n), "a neighbour index beyond the particles");
    assert!([m.len(), rho.len(), volume.len(), temperature.len(), cond.k_same_body.len()].iter().all(|&l| l == n));
    assert!(failed.is_none_or(|f| f.len() == n), "failed flags of another particle set");
    let row = SameBody { weight, list, kern, x, m, rho, volume, temperature, failed, eta2: ETA_SQ * h * h };
    dtemp_dt.par_iter_mut().enumerate().for_each(|(i, d)| {
        if failed.is_some_and(|f| f[i]) {
            return;
        }
        let sum = match isa {
            Isa::Baseline => row.sum(i, cond.k_same_body[i]),
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Isa::detect` picks this only where the processor has AVX2.
            Isa::Avx2 => unsafe { row.sum_avx2(i, cond.k_same_body[i]) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above, for AVX-512F.
            Isa::Avx512 => unsafe { row.sum_avx512(i, cond.k_same_body[i]) },
        };
        *d += sum / (rho[i] * cond.c_p[i]);
    });
}

/// What the same-body conduction sum of one particle reads.
struct SameBody<'a, W> {
    weight: &'a W,
    list: &'a PairList,
    kern: &'a PairKernel,
    x: &'a [Vec2],
    m: &'a [f64],
    rho: &'a [f64],
    volume: &'a [f64],
    temperature: &'a [f64],
    failed: Option<&'a [bool]>,
    /// η² h² (m²).
    eta2: f64,
}

impl<W: PairWeight> SameBody<'_, W> {
    /// Σ_j V_j k_ij (T_i − T_j) r_ij·∇W / (r² + η²h²) of particle i with pair conductivity
    /// `k_ij` (W K/m⁴ before the 1/(ρ c_p)), with [`pair_term`] in pair order as
    /// [`accumulate`]'s loop. Lanes past the particle's row compute pairs of the next rows (past
    /// the list's end they repeat its last pair), which are not summed.
    #[inline(always)]
    fn sum(&self, i: usize, k_ij: f64) -> f64 {
        let SameBody { weight, list, kern, x, m, rho, volume, temperature, failed, eta2 } = *self;
        let (x_i, t_i) = (x[i], temperature[i]);
        let range = list.range(i);
        let last = list.len().saturating_sub(1);
        let mut sum = 0.0;
        let mut start = range.start;
        while start < range.end {
            let count = BLOCK.min(range.end - start);
            let mut term = [0.0; BLOCK];
            for (l, term) in term.iter_mut().enumerate() {
                let k = (start + l).min(last);
                // SAFETY: k ≤ last < the list's length, that of the kernel gradients, and every j
                // of the list is below the particle count, the length of every field (both
                // checked in `accumulate_same_body`).
                let (g, x_j, t_j, vol_j) = unsafe {
                    let j = *list.j().get_unchecked(k) as usize;
                    let x_j = *x.get_unchecked(j);
                    // m_j · 1 / ρ_j is V_j to the bit; the ring weight keeps the order of operations.
                    let vol_j = if W::UNIT {
                        *volume.get_unchecked(j)
                    } else {
                        *m.get_unchecked(j) * weight.weight_of(x_i.x, x_j.x) / *rho.get_unchecked(j)
                    };
                    (*kern.grad_w.get_unchecked(k), x_j, *temperature.get_unchecked(j), vol_j)
                };
                *term = pair_term(vol_j, k_ij, t_i - t_j, x_i - x_j, g, eta2);
            }
            match failed {
                None => term[..count].iter().for_each(|t| sum += t),
                Some(f) => {
                    for (l, t) in term[..count].iter().enumerate() {
                        if !f[list.j()[start + l] as usize] {
                            sum += t;
                        }
                    }
                }
            }
            start += count;
        }
        sum
    }

    /// [`SameBody::sum`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn sum_avx2(&self, i: usize, k_ij: f64) -> f64 {
        self.sum(i, k_ij)
    }

    /// [`SameBody::sum`] compiled for AVX-512.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn sum_avx512(&self, i: usize, k_ij: f64) -> f64 {
        self.sum(i, k_ij)
    }
}

/// Add the conduction rate of every particle to `dtemp_dt` (K/s), over one pair list; with
/// `touching` (the lattice spacing per particle: a cross-body list), only pairs closer than their
/// mean spacing. `volume` is m_j/ρ_j per particle (read in place of the pair's own quotient when
/// the weight is 1); without `touching` the list is of one body's pairs. Pairs with a `failed`
/// particle are skipped.
#[allow(clippy::too_many_arguments)]
pub fn accumulate<W: PairWeight>(
    weight: &W,
    list: &PairList,
    kern: &PairKernel,
    x: &[Vec2],
    m: &[f64],
    rho: &[f64],
    volume: &[f64],
    (temperature, failed): (&[f64], Option<&[bool]>),
    cond: &Conductivity,
    h: f64,
    touching: Option<&[f64]>,
    image: impl Fn(Vec2) -> Vec2 + Sync,
    dtemp_dt: &mut [f64],
) {
    let eta2 = ETA_SQ * h * h;
    dtemp_dt.par_iter_mut().enumerate().for_each(|(i, d)| {
        if failed.is_some_and(|f| f[i]) {
            return;
        }
        let mut sum = 0.0;
        for k in list.range(i) {
            let j = list.j()[k] as usize;
            if failed.is_some_and(|f| f[j]) {
                continue;
            }
            let r_ij = x[i] - image(x[j]);
            if let Some(spacing) = touching
                && !crate::sph::contact::touching(r_ij.norm(), spacing[i], spacing[j])
            {
                continue;
            }
            let k_ij = match touching {
                None => cond.k_same_body[i],
                Some(_) => pair_conductivity(cond.k[i], cond.k[j]),
            };
            // m_j · 1 / ρ_j is V_j to the bit; the ring weight keeps the order of operations.
            let vol_j = if W::UNIT { volume[j] } else { m[j] * weight.weight(i, j) / rho[j] };
            sum += pair_term(vol_j, k_ij, temperature[i] - temperature[j], r_ij, kern.grad_w[k], eta2);
        }
        *d += sum / (rho[i] * cond.c_p[i]);
    });
}
