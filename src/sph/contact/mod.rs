//! Contact between bodies: a conservative penalty on the gap, compression only.
//!
//! The seed paper lets particles of one body act as SPH neighbours of the other. Done naively the
//! bodies weld (tension across the interface), and done as a pressure pair term over the kernel
//! support whose work is booked into e while the density never sees the other body, the interface
//! becomes an energy source (measured on the old contact: −1.4 to −2.4 KE0 drained from e,
//! kinetic energy above its initial value after contact). Here the bodies meet only through a
//! penalty potential on the gap of each cross-body pair, in the spirit of the pair contact of
//! Campbell, Vignjevic & Libersky (2000) and LAMMPS-SMD's particle contact, with its energy in
//! its own ledger:
//! ```text
//! φ_ij(r) = ½ k_ij (d_ij − r)²  for r < d_ij, else 0        (J per metre of depth)
//! F_ij    = k_ij (d_ij − r)⁺ r̂_ij  on i, −F_ij on j
//! d_ij    = (Δp_i + Δp_j)/2,   k_ij = 2 M_i M_j / (M_i + M_j),   M = ρ0 c_L0² = K + 4G/3
//! ```
//! d_ij is the pair's lattice spacing and M the reference longitudinal modulus of each body
//! (contact is close to uniaxial strain; the two halves act in series): both are constants, so
//! the force is the gradient of φ and the contact is conservative. The interface therefore carries
//! exactly the normal traction that the bodies push on it with (−p + s_nn of the surface
//! particles, since their own momentum equation holds the full stress), nothing in tension, and
//! no shear (frictionless). At the impact pressures of cold spray (≤ 30 GPa against M ≈ 2e11 Pa)
//! the overlap stays below ~15 % of a spacing. The velocity gradient and density rate stay within
//! each body: the work of the contact goes into motion and φ, never into e.
//!
//! With artificial viscosity on (`Contact::viscosity`), overlapping pairs (r < d_ij) also carry
//! Monaghan's viscous pair pressure, which damps the approach in the first instants; its work is
//! heat, added to e and to the viscous ledger like its same-body counterpart. It is limited to
//! overlapping pairs because viscosity acts only on approaching pairs: over the whole support,
//! material sliding along the interface (jetting) would feel the approaching half of its pairs and
//! not the receding half, a net lift that floats the splat (seen in Al at 900 m/s).
//!
//! Ledgers: φ summed over pairs is the stored contact energy (a function of the state, back to 0
//! once the bodies separate); the power of all interface forces on the motion is returned per
//! particle so the integrator can show, term by term, that work on motion = −(Δφ + heat).
//! Adhesion (tension through bonds) is the cohesive zone's job. Active when the plan has two
//! bodies or more.

pub mod cohesive_zone;
pub mod layer_average;
pub mod wall;

/// Two particles of different bodies count as in contact for the observables (contact surface,
/// contact length) when r_ij ≤ CONTACT_RANGE · d_ij with d_ij their current spacing (see
/// [`contact_distance`]): the penalty holds the surface layers at or just inside one spacing, the
/// next layer lies two spacings away or more.
pub const CONTACT_RANGE: f64 = 1.5;

/// Whether a cross-body pair at distance `r` (m) lies within the contact range of its spacing
/// `d_ij` (m): r ≤ `CONTACT_RANGE` · d_ij. The observables and the judgement pass the current
/// spacing ([`contact_distance`]), the surface impulse the lattice spacing.
#[inline]
pub fn in_contact_range(r: f64, d_ij: f64) -> bool {
    r <= CONTACT_RANGE * d_ij
}

/// Two particles of different bodies touch when r_ij ≤ TOUCHING · d_ij, d_ij their mean lattice
/// spacing (the range of the penalty), with room for the round-off of lattices laid exactly one
/// spacing apart. Bonds form, heat crosses and the bodies count as interacting only then.
pub const TOUCHING: f64 = 1.0 + 1e-9;

/// Whether a pair at distance `r` (m) with lattice spacings `dp_i`, `dp_j` (m) touches.
#[inline]
pub fn touching(r: f64, dp_i: f64, dp_j: f64) -> bool {
    r <= TOUCHING * 0.5 * (dp_i + dp_j)
}

/// Current particle spacing of a pair, d_ij = (√(m_i/ρ_i) + √(m_j/ρ_j))/2 (m, areal masses in
/// RZ; see `Simulation::spacing_of`): the area per particle in the lattice plane, so it follows
/// compression.
#[inline]
pub fn contact_distance(sim: &crate::sph::Simulation, i: usize, j: usize) -> f64 {
    0.5 * (sim.spacing_of(i) + sim.spacing_of(j))
}

/// The length a pair force of the contact or the cohesive zone acts along: 1 (per metre of depth)
/// in plane strain; in RZ the circumference 2π r̄_ij at the pair's mean radius, the same for both
/// particles of the pair, so that the pair's forces on the two rings cancel and axial momentum is
/// conserved pair by pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ring {
    PerMetre,
    Axisymmetric,
}

impl Ring {
    /// The ring of a plan's geometry.
    pub fn of(geometry: crate::sph::plan::Geometry) -> Self {
        match geometry {
            crate::sph::plan::Geometry::PlaneStrain => Ring::PerMetre,
            crate::sph::plan::Geometry::Axisymmetric => Ring::Axisymmetric,
        }
    }

    /// The ring ratio r̄/r_i with which particle i weighs j in a pair sum (1 in plane strain; see
    /// `terms::hoop`).
    #[inline]
    pub fn ratio(self, xi: &Vec2, xj: &Vec2) -> f64 {
        match self {
            Ring::PerMetre => 1.0,
            Ring::Axisymmetric => 0.5 * (xi.x + xj.x) / xi.x,
        }
    }

    /// Length (m; 1 per metre of depth in plane strain) of the pair at `xi`, `xj`.
    #[inline]
    pub fn length(self, xi: &Vec2, xj: &Vec2) -> f64 {
        match self {
            Ring::PerMetre => 1.0,
            Ring::Axisymmetric => std::f64::consts::PI * (xi.x + xj.x),
        }
    }
}

use crate::sph::body::Particles;
use crate::sph::neighbours::{PairKernel, PairList};
use crate::sph::tensor::Vec2;
use crate::sph::terms::artificial_viscosity::PairViscosity;
use rayon::prelude::*;

/// Per-particle constants of the penalty: lattice spacing Δp (m) and reference longitudinal
/// modulus M = ρ0 c_L0² (Pa). Allocated only when the plan has contact.
#[derive(Clone, Debug, Default)]
pub struct Constants {
    pub spacing_m: Vec<f64>,
    pub modulus_pa: Vec<f64>,
}

impl Constants {
    pub fn new(particles: &Particles) -> Self {
        let mut c = Constants::default();
        for b in &particles.bodies {
            let m = b.material.reference_density() * b.material.longitudinal_wave_speed().powi(2);
            c.spacing_m.extend(std::iter::repeat_n(b.spacing_m, b.range.len()));
            c.modulus_pa.extend(std::iter::repeat_n(m, b.range.len()));
        }
        c
    }

    /// Penalty range d_ij (m) and stiffness k_ij (Pa) of a pair.
    #[inline]
    pub fn pair(&self, i: usize, j: usize) -> (f64, f64) {
        let (mi, mj) = (self.modulus_pa[i], self.modulus_pa[j]);
        (0.5 * (self.spacing_m[i] + self.spacing_m[j]), 2.0 * mi * mj / (mi + mj))
    }
}

/// Read-only fields for the contact loop.
pub struct Fields<'a> {
    pub x: &'a [Vec2],
    pub v: &'a [Vec2],
    /// Mass (per metre in plane strain, of the ring in RZ), kg/m or kg.
    pub m: &'a [f64],
    /// Mass in the pair sums: `m` in plane strain, the areal mass μ in RZ (kg/m).
    pub mu: &'a [f64],
    pub rho: &'a [f64],
    pub c: &'a [f64],
    pub ring: Ring,
}

/// Outputs of the contact loop, per particle.
pub struct Rates<'a> {
    /// Acceleration (added), m/s².
    pub dv_dt: &'a mut [Vec2],
    /// Specific internal energy rate (added): the viscous heating of overlapping pairs, W/kg.
    pub de_dt: &'a mut [f64],
    /// Viscous heating (added), W/kg.
    pub av_heating: &'a mut [f64],
    /// Power of all interface forces on the motion of particle i, m_i a_i^contact · v_i (W/m;
    /// written, not added).
    pub interface_power: &'a mut [f64],
    /// The contact's viscous heating of particle i alone (W/kg; written, not added).
    pub interface_heating: &'a mut [f64],
    /// Nominal normal traction on particle i, t_i = |F_i| / (Δp_i L_i) (Pa; written, not added):
    /// F_i = m_i a_i^contact the sum of its contact pair forces (penalty and contact viscosity),
    /// Δp_i its lattice spacing, L_i its own ring length (2π r_i in RZ, 1 in plane strain). The
    /// pair forces act along the pair axes and push only, so this is the normal load per lattice
    /// area of the surface; what the `contact_impulse` activation adds up.
    pub interface_traction: &'a mut [f64],
}

/// Add the contact rates of every particle.
pub fn accumulate<V: PairViscosity>(
    list: &PairList,
    kern: &PairKernel,
    f: &Fields,
    k: &Constants,
    visc: &V,
    out: Rates,
) {
    out.dv_dt
        .par_iter_mut()
        .zip(out.de_dt.par_iter_mut())
        .zip(out.av_heating.par_iter_mut())
        .zip(out.interface_power.par_iter_mut())
        .zip(out.interface_heating.par_iter_mut())
        .zip(out.interface_traction.par_iter_mut())
        .enumerate()
        .for_each(|(i, (((((dv, de), heat), power), own_heat), traction))| {
            let (mut force, mut acc, mut av) = (Vec2::zeros(), Vec2::zeros(), 0.0);
            for n in list.range(i) {
                let j = list.j()[n] as usize;
                let r_ij = f.x[i] - f.x[j];
                let r = r_ij.norm();
                let (d_ij, k_ij) = k.pair(i, j);
                if r >= d_ij || r <= 0.0 {
                    continue;
                }
                force += r_ij * (k_ij * (d_ij - r) / r) * f.ring.length(&f.x[i], &f.x[j]);
                let v_ij = f.v[i] - f.v[j];
                let pi = visc.pi(&r_ij, &v_ij, 0.5 * (f.c[i] + f.c[j]), 0.5 * (f.rho[i] + f.rho[j]));
                if pi != 0.0 {
                    let g = kern.grad_w[n];
                    let m_j = f.mu[j] * f.ring.ratio(&f.x[i], &f.x[j]);
                    acc -= g * (m_j * pi);
                    av += 0.5 * m_j * pi * v_ij.dot(&g);
                }
            }
            let a = acc + force / f.m[i];
            *dv += a;
            *de += av;
            *heat += av;
            *power = f.m[i] * a.dot(&f.v[i]);
            *own_heat = av;
            *traction = f.m[i] * a.norm() / (k.spacing_m[i] * f.ring.length(&f.x[i], &f.x[i]));
        });
}

/// Energy stored in the penalty, Σ over pairs of ½ k_ij (d_ij − r)²⁺ times the pair's ring length
/// (J per metre of depth in plane strain, J in RZ), each pair once, summed in blocks of particles
/// (`sums::blocked`: the same at any thread count).
pub fn stored_energy(list: &PairList, x: &[Vec2], k: &Constants, ring: Ring) -> f64 {
    let [sum] = crate::sph::sums::blocked(list.particles(), |i| {
        let mut sum = 0.0;
        for n in list.range(i) {
            let j = list.j()[n] as usize;
            if j <= i {
                continue;
            }
            let (d_ij, k_ij) = k.pair(i, j);
            let gap = d_ij - (x[i] - x[j]).norm();
            if gap > 0.0 {
                sum += 0.5 * k_ij * gap * gap * ring.length(&x[i], &x[j]);
            }
        }
        [sum]
    });
    sum
}
