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
use crate::sph::lanes::{BLOCK, Isa};
use crate::sph::neighbours::{PairKernel, PairList};
use crate::sph::tensor::{Mat2, Sym2, Vec2, mirror_mat, mirror_sym, mirror_vec};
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

/// What a block of pairs adds to particle i's sums, lane by lane (see [`Contribution`]).
#[derive(Clone, Copy)]
struct Lanes {
    stress: [[f64; BLOCK]; 2],
    acc: [[f64; BLOCK]; 2],
    visc_power: [f64; BLOCK],
    tensile_power: [f64; BLOCK],
}

/// What one pair adds to particle i's sums: the stress part of dv/dt before the 1/ρ_i, the pair
/// terms' part, the viscous power (W/kg, also the viscous heating) and the artificial-stress power
/// (W/kg, to be subtracted).
#[derive(Clone, Copy, Default)]
struct Contribution {
    stress: Vec2,
    acc: Vec2,
    visc_power: f64,
    tensile_power: f64,
}

/// The pair formula of the module header for particle i (position `x_i`, velocity `v_i`, sound
/// speed `c_i`, density `rho_i`, corrected stress `s_i`, artificial-stress side `t_i`) and one
/// neighbour j as i sees it, with the pair's mass `m_j` (weighted), kernel gradient `g` and value
/// `w` and the pair's viscosity switch (f_i + f_j)/2, one pair at a time: the form the mirrored pairs (RZ, next to the axis) take. The blocked
/// same-body pairs evaluate the same expressions component by component in [`lanes`]; the two
/// must stay in step (the bit-identity check of the RZ history covers both: its same-body pairs
/// go through `lanes`, its mirrored ones through this).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn contribution<V: PairViscosity, T: TensileCorrection>(
    visc: &V,
    tensile: &T,
    (x_i, v_i, c_i, rho_i, s_i, t_i): (Vec2, Vec2, f64, f64, Mat2, (Sym2, f64)),
    (x_j, v_j, c_j, rho_j, cs_j, t_j): (Vec2, Vec2, f64, f64, Mat2, (Sym2, f64)),
    (m_j, m_stress_j): (f64, f64),
    g: Vec2,
    w: f64,
    switch: f64,
) -> Contribution {
    let stress = (s_i + cs_j) * (g * (m_stress_j / rho_j));
    let r_ij = x_i - x_j;
    let v_ij = v_i - v_j;
    let pi = visc.pi(&r_ij, &v_ij, 0.5 * (c_i + c_j), 0.5 * (rho_i + rho_j)) * switch;
    let tg = tensile.pair(t_i, t_j, w).dot(&g);
    Contribution {
        stress,
        acc: (tg - g * pi) * m_j,
        visc_power: 0.5 * m_j * pi * v_ij.dot(&g),
        tensile_power: 0.5 * m_j * v_ij.dot(&tg),
    }
}

/// Accumulate the same-body momentum and energy rates of the particles `first..first + len`.
///
/// Each particle's pairs are taken in blocks (`sph::lanes`): the j-side fields are gathered into
/// lanes, the pair formula runs over the lanes in one vectorised loop, and the contributions are
/// then summed one by one in pair order, so the sums are those of a plain pair loop, bit for bit.
/// Mirrored pairs (RZ, next to the axis) follow, one at a time, through the same formula.
#[allow(clippy::too_many_arguments)]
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
    let isa = Isa::detect();
    // What the unchecked reads of `lanes` rely on.
    let n = f.x.len();
    assert!(kern.w.len() == list.len() && kern.grad_w.len() == list.len(), "kernel values of another list");
    assert!(list.indices_below(n), "a neighbour index beyond the particles");
    assert!([f.v.len(), f.m.len(), f.rho.len(), f.c.len(), f.corrected_stress.len()].iter().all(|&l| l == n));
    assert!(tensile.covers(n), "artificial-stress fields of another particle set");
    assert!(visc.covers(n), "viscosity switch of another particle set");
    let ctx = Row { weight, list, kern, f, visc, tensile, mirror };
    let pair_sums = |local: usize| {
        let i = first + local;
        match isa {
            Isa::Baseline => ctx.sums(i),
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Isa::detect` picks this only where the processor has AVX2.
            Isa::Avx2 => unsafe { ctx.sums_avx2(i) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above, for AVX-512F.
            Isa::Avx512 => unsafe { ctx.sums_avx512(i) },
        }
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

/// What the pair sums of one particle read.
struct Row<'a, W, V, T> {
    weight: &'a W,
    list: &'a PairList,
    kern: &'a PairKernel,
    f: &'a Fields<'a>,
    visc: &'a V,
    tensile: &'a T,
    mirror: Option<(&'a PairList, &'a PairKernel)>,
}

impl<W: PairWeight, V: PairViscosity, T: TensileCorrection> Row<'_, W, V, T> {
    /// dv/dt, de/dt, viscous heating and artificial-stress power of particle i.
    #[inline(always)]
    fn sums(&self, i: usize) -> (Vec2, f64, f64, f64) {
        let Row { weight, list, f, visc, tensile, mirror, .. } = *self;
        let own = (f.x[i], f.v[i], f.c[i], f.rho[i], f.corrected_stress[i], tensile.side(i));
        let switch_i = visc.switch(i);
        let mut sums = Sums::default();
        let range = list.range(i);
        let last = list.len().saturating_sub(1);
        let mut start = range.start;
        while start < range.end {
            let n = BLOCK.min(range.end - start);
            let c = lanes(self, own, switch_i, start, last);
            for l in 0..n {
                sums.add(&Contribution {
                    stress: Vec2::new(c.stress[0][l], c.stress[1][l]),
                    acc: Vec2::new(c.acc[0][l], c.acc[1][l]),
                    visc_power: c.visc_power[l],
                    tensile_power: c.tensile_power[l],
                });
            }
            start += n;
        }
        if let Some((ml, mk)) = mirror {
            for k in ml.range(i) {
                let j = ml.j()[k] as usize;
                let (x_j, v_j, cs_j) = (mirror_vec(f.x[j]), mirror_vec(f.v[j]), mirror_mat(f.corrected_stress[j]));
                let (r_j, w_j) = tensile.side(j);
                let other = (x_j, v_j, f.c[j], f.rho[j], cs_j, (mirror_sym(r_j), w_j));
                let m_j = f.m[j] * weight.weight(i, j);
                let m_stress_j = f.m[j] * weight.mirrored(i, j);
                let switch = 0.5 * (switch_i + visc.switch(j));
                sums.add(&contribution(visc, tensile, own, other, (m_j, m_stress_j), mk.grad_w[k], mk.w[k], switch));
            }
        }
        (sums.stress / f.rho[i] + sums.acc, f.stress_power[i] + sums.power, sums.av, sums.tp)
    }

    /// [`Row::sums`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn sums_avx2(&self, i: usize) -> (Vec2, f64, f64, f64) {
        self.sums(i)
    }

    /// [`Row::sums`] compiled for AVX-512.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn sums_avx512(&self, i: usize) -> (Vec2, f64, f64, f64) {
        self.sums(i)
    }
}

/// Running sums of one particle's pairs.
#[derive(Default)]
struct Sums {
    stress: Vec2,
    acc: Vec2,
    power: f64,
    av: f64,
    tp: f64,
}

impl Sums {
    #[inline(always)]
    fn add(&mut self, c: &Contribution) {
        self.stress += c.stress;
        self.acc += c.acc;
        self.power += c.visc_power;
        self.av += c.visc_power;
        self.tp -= c.tensile_power;
    }
}

type Own = (Vec2, Vec2, f64, f64, Mat2, (Sym2, f64));

/// The pair formula of [`contribution`] over the block of pairs `start..start + BLOCK` of the
/// list (lanes past the list's end repeat its last pair, `last`; lanes past the particle's row
/// compute pairs of the next rows, and the caller sums neither), written out per scalar component
/// with the same operations in the same order (so the same values), in three loops without
/// branches that the compiler vectorises: the neighbour fields are gathered and the parts before
/// the artificial stress's power of the kernel ratio computed, the power is raised
/// (square-and-multiply over the lanes, as `powi` does), the rest follows. The fields are read
/// straight from the particle arrays inside the vector loop (gathers): copying them into lanes
/// one by one first stalled every vector load on the scalar stores it followed (no faster than
/// the plain loop, measured).
#[inline(always)]
fn lanes<W: PairWeight, V: PairViscosity, T: TensileCorrection>(
    row: &Row<W, V, T>,
    own: Own,
    switch_i: f64,
    start: usize,
    last: usize,
) -> Lanes {
    let Row { weight, list, kern, f, visc, tensile, .. } = *row;
    let (x_i, v_i, c_i, rho_i, s_i, (r_i, w_i)) = own;
    let mut out = Lanes {
        stress: [[0.0; BLOCK]; 2],
        acc: [[0.0; BLOCK]; 2],
        visc_power: [0.0; BLOCK],
        tensile_power: [0.0; BLOCK],
    };
    let (mut pi, mut w_pair, mut w_side, mut m) = ([0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK]);
    let (mut gx, mut gy, mut vx, mut vy) = ([0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK]);
    let mut r = [[0.0; BLOCK]; 3];
    for l in 0..BLOCK {
        let k = (start + l).min(last);
        // SAFETY: k ≤ last < the list's length, which is that of the kernel arrays, and every j of
        // the list is below the particle count, the length of every field (both checked in
        // `compute`).
        let (g, w, x_j, v_j, m_j, rho_j, c_j, cs_j, (r_j, w_j), switch_j) = unsafe {
            let j = *list.j().get_unchecked(k) as usize;
            (
                *kern.grad_w.get_unchecked(k),
                *kern.w.get_unchecked(k),
                *f.x.get_unchecked(j),
                *f.v.get_unchecked(j),
                *f.m.get_unchecked(j),
                *f.rho.get_unchecked(j),
                *f.c.get_unchecked(j),
                *f.corrected_stress.get_unchecked(j),
                tensile.side_unchecked(j),
                visc.switch_unchecked(j),
            )
        };
        let m_j = m_j * weight.weight_of(x_i.x, x_j.x);
        let vol = m_j / rho_j;
        let (gvx, gvy) = (g.x * vol, g.y * vol);
        let (m00, m01) = (s_i[(0, 0)] + cs_j[(0, 0)], s_i[(0, 1)] + cs_j[(0, 1)]);
        let (m10, m11) = (s_i[(1, 0)] + cs_j[(1, 0)], s_i[(1, 1)] + cs_j[(1, 1)]);
        out.stress[0][l] = m00 * gvx + m01 * gvy;
        out.stress[1][l] = m10 * gvx + m11 * gvy;
        let (rx, ry) = (x_i.x - x_j.x, x_i.y - x_j.y);
        (vx[l], vy[l]) = (v_i.x - v_j.x, v_i.y - v_j.y);
        pi[l] = visc.pi_of(vx[l] * rx + vy[l] * ry, rx * rx + ry * ry, 0.5 * (c_i + c_j), 0.5 * (rho_i + rho_j))
            * (0.5 * (switch_i + switch_j));
        (w_pair[l], w_side[l]) = (w, w_j);
        (gx[l], gy[l], m[l]) = (g.x, g.y, m_j);
        (r[0][l], r[1][l], r[2][l]) = (r_j.xx, r_j.yy, r_j.xy);
    }
    // Most blocks hold no pair that has clumped: their artificial-stress terms are zero and the
    // ratio, its power and the term are skipped (the sums get the same values: a zero term adds
    // nothing to the pair's acceleration and power).
    if !(0..BLOCK).any(|l| tensile.may_clump(w_i, w_side[l], w_pair[l])) {
        for l in 0..BLOCK {
            let (gx, gy, m_j) = (gx[l], gy[l], m[l]);
            out.acc[0][l] = -(gx * pi[l]) * m_j;
            out.acc[1][l] = -(gy * pi[l]) * m_j;
            out.visc_power[l] = 0.5 * m_j * pi[l] * (vx[l] * gx + vy[l] * gy);
        }
        return out;
    }
    let mut ratio = [0.0; BLOCK];
    for l in 0..BLOCK {
        ratio[l] = tensile.ratio(w_i, w_side[l], w_pair[l]);
    }
    let n = tensile.exponent();
    let mut power = [1.0; BLOCK];
    if n != 0 {
        let (mut base, mut bits) = (ratio, n.unsigned_abs());
        loop {
            if bits & 1 != 0 {
                for l in 0..BLOCK {
                    power[l] *= base[l];
                }
            }
            bits >>= 1;
            if bits == 0 {
                break;
            }
            for l in 0..BLOCK {
                base[l] *= base[l];
            }
        }
        if n < 0 {
            for p in power.iter_mut() {
                *p = 1.0 / *p;
            }
        }
    }
    for l in 0..BLOCK {
        let r_j = Sym2 { xx: r[0][l], yy: r[1][l], xy: r[2][l] };
        let t = tensile.finish(r_i, r_j, ratio[l], power[l]);
        let (gx, gy, m_j) = (gx[l], gy[l], m[l]);
        let (tgx, tgy) = (t.xx * gx + t.xy * gy, t.xy * gx + t.yy * gy);
        out.acc[0][l] = (tgx - gx * pi[l]) * m_j;
        out.acc[1][l] = (tgy - gy * pi[l]) * m_j;
        out.visc_power[l] = 0.5 * m_j * pi[l] * (vx[l] * gx + vy[l] * gy);
        out.tensile_power[l] = 0.5 * m_j * (vx[l] * tgx + vy[l] * tgy);
    }
    out
}
