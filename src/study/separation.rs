//! The deposition judgement in physical units, on the attached piece, run until decided
//! (`judgement = "separation"`, the default).
//!
//! The seed's judgement (`rebound_distance`, see `study::impact`) reads a mean gap against a
//! quarter lattice spacing at a fixed 100 ns after contact: a threshold that shrinks with the
//! spacing and a time too short for the borderline cases (bonds still opening, the particle
//! already moving away). Here the outcome is a state of the attached piece (the largest connected
//! piece of the particle body, `observables::attached`; fragments torn off by jetting and their
//! bonds do not count):
//! ```text
//! v_n   = v̄_attached·ŷ                            normal separation speed of its centre of mass
//! K_rel = ½ M |v̄_attached|²                        kinetic energy relative to the substrate
//! C     = Σ_intact σ0 δc w_b W(λ_b → 1) A_b           work still needed to break the intact bonds
//! f_b   = bonded / contact                           bonded fraction of the piece's interface
//!
//! rebounded  when no intact bond is left, no cross-body pair of the piece lies within the
//!            contact range (1.5 d_ij, `contact::CONTACT_RANGE`), and v_n > v_s;
//! deposited  when K_rel < C and f_b ≥ f_min, and, from t_i after contact on (the impact
//!            itself has v_n ≤ 0 while crushing), the normal velocity has either reversed (the
//!            piece, of unchanged mass, moved away faster than v_s and the bonds pulled it back to
//!            v_n ≤ −v_s) or
//!            decayed (v_n ≤ v_s without a break for t_i);
//! detached  when, from t_i after contact on, the piece has had no intact bond and has not left
//!            (v_n ≤ v_s) for t_i: nothing holds it and nothing drives it away, so nothing that
//!            acts can change that (the penalty only pushes; a dormant bond of a gated zone
//!            gains strength only while its measure grows, which a piece at rest on its
//!            interface does not make it do); not deposited;
//! at the cap t_cap = k (D/v + D/c_L + δc/v_s) after contact: rebounded as above, deposited when
//!            K_rel < C, f_b ≥ f_min and v_n ≤ v_s now, undecided otherwise;
//! t_i = D/v + 2 D/c_L  (the crush time of the particle plus an elastic round trip across it)
//! ```
//! Velocities are taken in the lab frame, the rest frame of the substrate's fixed bottom: the
//! substrate's own centre-of-mass velocity is not a rest frame, since the fixed bottom takes
//! momentum in and out as waves reflect there (with it subtracted, the normal velocity of a
//! particle in free flight after its rebound moved by 20 % between the decision and the cap,
//! 10 cells, 300 m/s, while in the lab frame it stays constant).
//! In RZ the centre of mass of an axisymmetric piece moves along the axis only: the mass-weighted
//! mean of the radial velocities is the rate at which the splat spreads (or recoils), a motion of
//! the piece's material that moves its centre of mass nowhere and carries none of the energy
//! that could separate the piece, so v̄ keeps only its axial component there. (Session 12, a
//! 550 m/s impact at 20 cells without bonds: after the crush that mean radial velocity swings
//! between −0.7 and +2.1 m/s; near the balance a held piece moves at less than v_s = 2 m/s, so
//! counted in K_rel the swing alone is of the size of the piece's whole motion.)
//!
//! Why the contact range and not the kernel support 2h: in this solver no cross-body term reaches
//! beyond the pair's spacing d_ij (the penalty, the contact viscosity, conduction and bond
//! formation all act only on touching pairs; the bodies do not see each other in their SPH
//! sums), so half a spacing of clearance beyond it means that nothing can act between the bodies
//! any more. Waiting for 2h (2.6 spacings) would take a particle leaving at 10 m/s 650 ns at 10
//! cells, past any sensible cap, for no physical reason.
//!
//! with v_s the separation speed, f_min the smallest bonded fraction, k the cap factor (the
//! scene's `[deposition]`), D the particle's diameter, v the impact speed and c_L its
//! longitudinal wave speed. The elastic energy stored at the end of the crush drives the rebound
//! within about an elastic round trip after the crush, so the hold t_i sees the velocity rise
//! above v_s if it is going to.
//!
//! The separation budget is reported beside the outcome, so it can be set beside the A−R energy
//! model (Wu et al. 2006) directly: the adhesion energy A_sim = work done on bonds so far (on the
//! broken ones, and on the partly opened intact ones) + C, and the rebound energy R_sim = the
//! largest ½ M v_n⁺² of the attached piece. Energies are J per metre of depth in plane strain and
//! J in RZ (the unit of the run's energy ledger). Checked every [`CHECK_EVERY`] steps.

use super::observables::{self, PARTICLE};
use crate::sph::Simulation;
use crate::sph::contact::cohesive_zone::{Fields, Softening};
use crate::sph::contact::{Ring, contact_distance, in_contact_range};
use crate::sph::plan::Geometry;
use serde::{Deserialize, Serialize};

/// Steps between two checks of the judgement.
pub const CHECK_EVERY: u64 = 10;

/// The settings of the judgement (from the scene's `[deposition]`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct Settings {
    /// Separation speed v_s (m/s).
    pub speed_m_per_s: f64,
    /// Smallest bonded fraction f_min of a deposit (1).
    pub min_bonded_fraction: f64,
    /// Cap factor k of the decision time (1).
    pub cap_factor: f64,
}

/// The separation budget and the state the decision was taken on.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Budget {
    /// A_sim: work done on bonds so far plus the capacity of the intact ones (J/m, J in RZ).
    pub adhesion_energy_j_per_m: f64,
    /// R_sim: the largest outward kinetic energy ½ M v_n⁺² of the attached piece (J/m, J in RZ).
    pub rebound_energy_j_per_m: f64,
    /// C: work still needed to break the intact bonds of the attached piece (J/m, J in RZ).
    pub intact_capacity_j_per_m: f64,
    /// K_rel at the decision (J/m, J in RZ).
    pub relative_kinetic_energy_j_per_m: f64,
    /// v_n at the decision (m/s, positive away from the substrate).
    pub normal_velocity_m_per_s: f64,
    /// f_b at the decision (1; 0 when nothing touches).
    pub bonded_fraction: f64,
    /// Intact (active) bonds of the attached piece at the decision.
    pub intact_bonds: u64,
    /// Particles of the attached piece.
    pub attached_particles: usize,
    /// Time after contact at which the outcome was decided (s); `None`: undecided at the cap.
    pub decided_after_contact_s: Option<f64>,
    /// The hold t_i and the cap t_cap of this run (s).
    pub hold_s: f64,
    pub cap_s: f64,
}

/// What one check concluded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Verdict {
    Rebounded,
    Deposited,
    /// No intact bond and not leaving for the hold t_i (see the module header).
    Detached,
    /// Past the cap without a decision.
    Undecided,
    /// Not yet decided: keep running.
    Open,
}

/// The judgement of one run, fed a state every check.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Tracker {
    settings: Settings,
    contact_time_s: f64,
    hold_s: f64,
    cap_s: f64,
    candidate_since_s: Option<f64>,
    /// The piece's mass when it started to move away faster than v_s (since it was last pulled
    /// back); `None` while it is not leaving.
    leaving_mass: Option<f64>,
    /// Since when the piece has had no intact bond without leaving (after t_i); `None` otherwise.
    #[serde(default)]
    unbonded_since_s: Option<f64>,
    budget: Budget,
}

impl Tracker {
    /// A tracker for `sim`, whose first contact was at `contact_time_s`.
    pub fn new(sim: &Simulation, settings: Settings, contact_time_s: f64) -> Self {
        let plan = &sim.plan;
        let d = plan.diameter_m(PARTICLE);
        let v = plan.bodies[PARTICLE].velocity_m_per_s[1].abs().max(1e-9);
        let c = plan.bodies[PARTICLE].material.longitudinal_wave_speed();
        let delta_c = plan.contact.and_then(|c| c.cohesive_zone).map_or(0.0, |z| z.delta_c_m);
        let hold_s = d / v + 2.0 * d / c;
        let cap_s = settings.cap_factor * (d / v + d / c + delta_c / settings.speed_m_per_s);
        Tracker {
            settings,
            contact_time_s,
            hold_s,
            cap_s,
            candidate_since_s: None,
            leaving_mass: None,
            unbonded_since_s: None,
            budget: Budget { hold_s, cap_s, ..Default::default() },
        }
    }

    /// Judge the current state of `sim` (see the module header).
    pub fn check(&mut self, sim: &Simulation) -> Verdict {
        let since_contact = sim.time_s - self.contact_time_s;
        let keep = observables::attached(sim, PARTICLE);
        let p = &sim.particles;
        let (mut mass, mut momentum) = (0.0, crate::sph::tensor::Vec2::zeros());
        for i in p.bodies[PARTICLE].range.clone().filter(|&i| keep[i]) {
            mass += p.m[i];
            momentum += p.state.v[i] * p.m[i];
        }
        // The substrate's bottom is fixed, so the lab frame is its rest frame; in RZ the centre of
        // mass moves along the axis only (see the header).
        let mut v_rel = momentum / mass;
        if sim.plan.geometry == Geometry::Axisymmetric {
            v_rel.x = 0.0;
        }
        let v_n = v_rel.y;
        let k_rel = 0.5 * mass * v_rel.norm_squared();
        let list = &sim.neighbours.cross;
        let near = p.bodies[PARTICLE].range.clone().filter(|&i| keep[i]).any(|i| {
            list.range(i).any(|k| {
                let j = list.j()[k] as usize;
                in_contact_range((p.state.x[i] - p.state.x[j]).norm(), contact_distance(sim, i, j))
            })
        });
        let (capacity, intact) = match (&sim.bonds, sim.plan.contact.and_then(|c| c.cohesive_zone)) {
            (Some(bonds), Some(zone)) => {
                let on_piece = |i: usize, j: usize| keep[i] || keep[j];
                let mu = sim.areal_mass();
                let fields = Fields {
                    x: &p.state.x,
                    v: &p.state.v,
                    m: &p.m,
                    mu: &mu,
                    rho: &p.state.rho,
                    ring: Ring::of(sim.plan.geometry),
                    softening: Softening::of(&zone, p.state.temperature.as_deref(), p),
                };
                bonds.capacity(&zone, &fields, on_piece)
            }
            _ => (0.0, 0),
        };
        let (contact, bonded) = observables::interface_of(sim, &keep);
        let fraction = if contact > 0.0 { bonded / contact } else { 0.0 };
        let b = &mut self.budget;
        b.rebound_energy_j_per_m = b.rebound_energy_j_per_m.max(0.5 * mass * v_n.max(0.0).powi(2));
        b.intact_capacity_j_per_m = capacity;
        b.adhesion_energy_j_per_m = sim.ledger.adhesion_work_j_per_m + capacity;
        b.relative_kinetic_energy_j_per_m = k_rel;
        b.normal_velocity_m_per_s = v_n;
        b.bonded_fraction = fraction;
        b.intact_bonds = intact;
        b.attached_particles = keep.iter().filter(|k| **k).count();

        let s = &self.settings;
        if intact == 0 && !near && v_n > s.speed_m_per_s {
            b.decided_after_contact_s = Some(since_contact);
            return Verdict::Rebounded;
        }
        let held = k_rel < capacity && fraction >= s.min_bonded_fraction;
        // Only after the impact itself (t_i): while it crushes, the attached piece's centre of
        // mass can swing up and down as fragments leave it or rejoin it (seen at 1200 m/s,
        // 10 cells: a "reversal" 35 ns after contact).
        let settled = since_contact >= self.hold_s;
        // A reversal counts only for the same piece: when a fragment leaves or rejoins it, its
        // centre-of-mass velocity jumps without any force acting, so the swing is not read as
        // bonds pulling it back (the mass it had when it started to leave must still be there).
        let same_piece = self.leaving_mass.is_some_and(|m0| (mass - m0).abs() <= 1e-3 * m0);
        let reversed = settled && same_piece && v_n <= -s.speed_m_per_s;
        if settled && v_n > s.speed_m_per_s {
            if !same_piece {
                self.leaving_mass = Some(mass);
            }
        } else if reversed || !same_piece {
            self.leaving_mass = None;
        }
        let decaying = settled && v_n <= s.speed_m_per_s && held;
        self.candidate_since_s = if decaying { self.candidate_since_s.or(Some(sim.time_s)) } else { None };
        let decayed = self.candidate_since_s.is_some_and(|t0| sim.time_s - t0 >= self.hold_s);
        let at_cap = since_contact >= self.cap_s * (1.0 - 1e-12);
        if held && (reversed || decayed || (at_cap && v_n <= s.speed_m_per_s)) {
            b.decided_after_contact_s = Some(since_contact);
            return Verdict::Deposited;
        }
        let unbonded = settled && intact == 0 && v_n <= s.speed_m_per_s;
        self.unbonded_since_s = if unbonded { self.unbonded_since_s.or(Some(sim.time_s)) } else { None };
        if self.unbonded_since_s.is_some_and(|t0| sim.time_s - t0 >= self.hold_s) {
            b.decided_after_contact_s = Some(since_contact);
            return Verdict::Detached;
        }
        if at_cap {
            b.decided_after_contact_s = None;
            return Verdict::Undecided;
        }
        Verdict::Open
    }

    /// The budget as of the latest check.
    pub fn budget(&self) -> Budget {
        self.budget
    }

    /// The cap t_cap after contact (s).
    pub fn cap_s(&self) -> f64 {
        self.cap_s
    }
}
