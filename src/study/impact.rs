//! One impact run judged for deposition.
//!
//! Two judgements (`[deposition] judgement`): `separation`, the default, decides in physical
//! units on the attached piece and runs until decided (`study::separation`, where the why is);
//! `rebound_distance` is the seed paper's, described here and kept to reproduce it. Both report
//! the rebound distance; the separation judgement adds its budget (A_sim, R_sim).
//!
//! Rebound distance (Manap et al. 2011): the mean distance between the particle's contact surface
//! and the substrate, a stated time after the impact; zero means deposited. Here:
//! - the contact surface S is every particle of the particle body that has come into contact
//!   with a substrate particle (within `contact::CONTACT_RANGE` times their spacing);
//! - impact is the first such contact; the observation time is `observe_after_contact_s` later;
//! - the gap of i ∈ S is how far it has moved away from the substrate since its closest approach:
//!   its distance to the nearest substrate particle now minus the smallest such distance it ever
//!   had, floored at 0 (measuring from the closest approach, not from a nominal spacing, removes
//!   the ~0.1 d stand-off of an SPH contact); the rebound distance is the mean gap over the
//!   particles of S still attached to the particle (fragments torn off by jetting are left out,
//!   see `observables::attached`);
//! - the outcome is `rebounded` when the rebound distance exceeds `threshold_spacings` lattice
//!   spacings and no cohesive bond holds the particle any more; `deposited` otherwise. The second
//!   condition is ours: a splat bonded at its centre whose rim has curled up has a mean gap of a
//!   spacing or two (seen at 300–600 m/s with a strong cohesive zone), yet it sticks.
//!
//! Two shortcuts of the seed's judgement, both optional and both tested to leave the outcome
//! unchanged (under the separation judgement the free flight is coasted the same way, and
//! `early_stop = false` runs to the cap and decides there): the free flight
//! before contact is skipped exactly (`Simulation::coast`), and a run stops early once a rebound is
//! decided: no active bond left, no cross-body pair within the contact range (no force or heat
//! passes between the bodies any more), the particle's centre of mass moving up (away from the substrate,
//! whose bottom is fixed), and the rebound distance already above the threshold. The rebound distance reported for an early stop is
//! extrapolated to the observation time at the separation speed (flagged as such).

use super::observables::{self, PARTICLE, SUBSTRATE};
use crate::sph::contact::cohesive_zone::BondCounts;
use crate::sph::contact::{contact_distance, in_contact_range};
use crate::sph::diagnostics::{self, Energy};
use crate::sph::{Plan, Simulation, SimulationError};
use serde::{Deserialize, Serialize};
use std::time::Instant;

use super::separation::{Budget, CHECK_EVERY, Tracker, Verdict};
pub use crate::scene::study::{Criteria, Judgement};

/// Deposited or rebounded.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Deposited,
    Rebounded,
    /// Separation judgement only: no bond holds the piece and it does not leave (it lies on the
    /// substrate unbonded, see `study::separation`); not deposited.
    Detached,
    /// Separation judgement only: neither decided by the cap.
    Undecided,
}

impl Outcome {
    /// The name used in tables and files.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Deposited => "deposited",
            Outcome::Rebounded => "rebounded",
            Outcome::Detached => "detached",
            Outcome::Undecided => "undecided",
        }
    }
}

/// Result of one judged impact.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ImpactResult {
    pub speed_m_per_s: f64,
    pub outcome: Outcome,
    /// Rebound distance at the observation time (m).
    pub rebound_distance_m: f64,
    /// Whether the rebound distance was extrapolated from an early stop.
    pub rebound_distance_extrapolated: bool,
    /// Threshold used (m).
    pub rebound_threshold_m: f64,
    /// Time of first contact (s); `None` if the bodies never touched.
    pub contact_time_s: Option<f64>,
    /// Time at which the outcome was taken (s).
    pub observed_at_s: f64,
    pub stopped_early: bool,
    /// Coefficient of restitution: upward particle speed over impact speed (negative while the
    /// particle still moves into the substrate).
    pub restitution: f64,
    /// Length of interface held by active bonds, on the particle side (m; in RZ the length in the
    /// meridional plane).
    pub bonded_length_m: f64,
    /// RZ only: the particle's contact area with the substrate at the observation time (m²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_area_m2: Option<f64>,
    /// RZ only: the area of that interface held by active bonds (m²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bonded_area_m2: Option<f64>,
    /// RZ only: bonded area over contact area (`None` also when nothing is in contact).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bonded_fraction: Option<f64>,
    /// Separation judgement only: the separation budget and the state the outcome was decided
    /// on (see `study::separation`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub separation: Option<Budget>,
    pub bonds: Option<BondCounts>,
    pub flattening_ratio: f64,
    pub height_ratio: f64,
    pub crater_depth_m: f64,
    /// Peak temperature and plastic strain among contact-surface particles (K, 1).
    pub interface_max_temperature_k: Option<f64>,
    pub interface_max_plastic_strain: f64,
    /// Particles failed in tension at the observation time (under a failure model only; see
    /// `sph::plan::SpallModel`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failed_particles: Option<usize>,
    pub energy: Energy,
    pub particles: usize,
    pub steps: u64,
    pub wall_time_s: f64,
}

/// The particle's contact surface, tracked during a run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Surface {
    /// Whether each particle has been in contact with the substrate.
    pub ever: Vec<bool>,
    /// Closest approach of each particle to the substrate (m; ∞ until it comes within reach).
    pub closest: Vec<f64>,
    pub contact_time_s: Option<f64>,
}

/// What the latest surface update saw.
pub struct Proximity {
    /// Some particle of the particle body is in contact with the substrate.
    pub touching: bool,
    /// Some cross-body pair is within its lattice spacing, the range of the contact penalty,
    /// of its viscosity and of heat conduction across the interface (the bodies still interact).
    pub interacting: bool,
}

impl Surface {
    pub fn new(n: usize) -> Self {
        Surface { ever: vec![false; n], closest: vec![f64::INFINITY; n], contact_time_s: None }
    }

    /// Record contacts and closest approaches of the current state.
    pub fn update(&mut self, sim: &Simulation) -> Proximity {
        let p = &sim.particles;
        let list = &sim.neighbours.cross;
        let spacing = |i: usize| p.bodies[p.body[i] as usize].spacing_m;
        let mut seen = Proximity { touching: false, interacting: false };
        for i in p.bodies[PARTICLE].range.clone() {
            for k in list.range(i) {
                let j = list.j()[k] as usize;
                let r = (p.state.x[i] - p.state.x[j]).norm();
                seen.interacting |= crate::sph::contact::touching(r, spacing(i), spacing(j));
                self.closest[i] = self.closest[i].min(r);
                if in_contact_range(r, contact_distance(sim, i, j)) {
                    self.ever[i] = true;
                    seen.touching = true;
                }
            }
        }
        if seen.touching && self.contact_time_s.is_none() {
            self.contact_time_s = Some(sim.time_s);
        }
        seen
    }

    /// Rebound distance (m) of the current state: the mean over the contact surface of how far
    /// each particle now lies beyond its closest approach to the substrate.
    pub fn rebound_distance(&self, sim: &Simulation) -> f64 {
        let p = &sim.particles;
        let sub = p.bodies[SUBSTRATE].range.clone();
        let keep = observables::attached(sim, PARTICLE);
        let (mut sum, mut count) = (0.0, 0usize);
        for i in p.bodies[PARTICLE].range.clone().filter(|&i| self.ever[i] && keep[i]) {
            let nearest =
                sub.clone().map(|j| (p.state.x[i] - p.state.x[j]).norm_squared()).fold(f64::INFINITY, f64::min);
            sum += (nearest.sqrt() - self.closest[i]).max(0.0);
            count += 1;
        }
        if count == 0 { 0.0 } else { sum / count as f64 }
    }
}

/// Run `plan` until `after_contact_s` after the first contact (free flight skipped exactly when
/// `skip_free_flight`); returns the simulation and the contact surface.
pub fn run_past_contact(
    plan: Plan,
    after_contact_s: f64,
    skip_free_flight: bool,
) -> Result<(Simulation, Surface), SimulationError> {
    let mut run = PastContact::new(plan, after_contact_s, skip_free_flight);
    while !run.advance()? {}
    Ok(run.finish())
}

/// A simulation of `plan` at t = 0 with an empty contact surface, its free flight coasted
/// exactly when `skip_free_flight`.
fn start(plan: Plan, skip_free_flight: bool) -> (Simulation, Surface) {
    let mut sim = Simulation::new(plan);
    let surface = Surface::new(sim.particles.len());
    if skip_free_flight {
        let t = sim.free_flight_time();
        if t > 0.0 {
            sim.coast(t);
        }
    }
    (sim, surface)
}

/// [`run_past_contact`] one step at a time, so that it can be checkpointed and continued.
pub struct PastContact {
    sim: Simulation,
    surface: Surface,
    after_contact_s: f64,
}

/// A [`PastContact`] at a step boundary.
#[derive(Serialize, Deserialize)]
pub struct PastContactCheckpoint {
    sim: crate::sph::checkpoint::Checkpoint,
    surface: Surface,
    after_contact_s: f64,
}

impl PastContact {
    pub fn new(plan: Plan, after_contact_s: f64, skip_free_flight: bool) -> Self {
        let (sim, surface) = start(plan, skip_free_flight);
        PastContact { sim, surface, after_contact_s }
    }

    /// The simulation as it stands.
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// Record contacts and, unless the time is reached, take one step (`true`: reached).
    pub fn advance(&mut self) -> Result<bool, SimulationError> {
        self.surface.update(&self.sim);
        let due = self.surface.contact_time_s.is_some_and(|tc| self.sim.time_s >= tc + self.after_contact_s);
        if due || self.sim.finished() {
            return Ok(true);
        }
        self.sim.step()?;
        Ok(false)
    }

    pub fn checkpoint(&self) -> PastContactCheckpoint {
        PastContactCheckpoint {
            sim: crate::sph::checkpoint::Checkpoint::of(&self.sim),
            surface: self.surface.clone(),
            after_contact_s: self.after_contact_s,
        }
    }

    pub fn restore(
        plan: Plan,
        kept: PastContactCheckpoint,
        path: &std::path::Path,
    ) -> Result<Self, crate::sph::checkpoint::CheckpointError> {
        let sim = kept.sim.restore(plan, path)?;
        Ok(PastContact { sim, surface: kept.surface, after_contact_s: kept.after_contact_s })
    }

    pub fn finish(self) -> (Simulation, Surface) {
        (self.sim, self.surface)
    }
}

/// Run `plan` (a particle–substrate scene) and judge the outcome.
pub fn run(plan: Plan, criteria: &Criteria) -> Result<ImpactResult, SimulationError> {
    run_with_simulation(plan, criteria).map(|(_, r)| r)
}

/// [`run`], also handing back the simulation in its final state (for its ledgers and invariants).
pub fn run_with_simulation(plan: Plan, criteria: &Criteria) -> Result<(Simulation, ImpactResult), SimulationError> {
    let mut judging = Judging::new(plan, *criteria);
    while !judging.advance()? {}
    Ok(judging.finish())
}

/// A judged impact in progress, advanced one step at a time, so that it can be checkpointed
/// between two steps and continued ([`Judging::checkpoint`], [`Judging::restore`]) with the same
/// outcome, bit for bit.
pub struct Judging {
    sim: Simulation,
    criteria: Criteria,
    /// Judge's state, kept by a checkpoint.
    judge: JudgeState,
    /// Wall time of this process's share of the run.
    start: Instant,
}

/// What the judgement has gathered so far: the contact surface, the separation tracker, the
/// seed judgement's early-stop results, and the wall time of earlier parts of the run.
#[derive(Serialize, Deserialize)]
struct JudgeState {
    surface: Surface,
    tracker: Option<Tracker>,
    verdict: Verdict,
    extrapolated: Option<f64>,
    stopped_early: bool,
    earlier_wall_s: f64,
}

/// A [`Judging`] at a step boundary (see `sph::checkpoint`).
#[derive(Serialize, Deserialize)]
pub struct JudgingCheckpoint {
    sim: crate::sph::checkpoint::Checkpoint,
    criteria: Criteria,
    judge: JudgeState,
}

impl Judging {
    /// A judged impact of `plan` at t = 0 (its free flight coasted when the criteria say so).
    pub fn new(plan: Plan, criteria: Criteria) -> Self {
        let (sim, surface) = start(plan, criteria.skip_free_flight);
        let judge = JudgeState {
            surface,
            tracker: None,
            verdict: Verdict::Open,
            extrapolated: None,
            stopped_early: false,
            earlier_wall_s: 0.0,
        };
        Judging { sim, criteria, judge, start: Instant::now() }
    }

    /// The simulation as it stands.
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// Look at the current state and, unless the outcome is taken now, take one step. `true`:
    /// the outcome is taken, call [`Judging::finish`].
    pub fn advance(&mut self) -> Result<bool, SimulationError> {
        let (sim, criteria, j) = (&mut self.sim, &self.criteria, &mut self.judge);
        let seen = j.surface.update(sim);
        match criteria.judgement {
            Judgement::ReboundDistance => {
                if let Some(tc) = j.surface.contact_time_s
                    && sim.time_s >= tc + criteria.observe_after_contact_s
                {
                    return Ok(true);
                }
                if criteria.early_stop && j.surface.contact_time_s.is_some() && !seen.interacting && sim.step % 10 == 0
                {
                    let bonded = sim.bonds.as_ref().is_some_and(|b| b.counts.active > 0);
                    let (_, v_p) = diagnostics::body_centre(sim, PARTICLE);
                    // The substrate's bottom is fixed, so the lab frame is its rest frame.
                    let separating = v_p.y;
                    if !bonded && separating > 0.0 {
                        let d = j.surface.rebound_distance(sim);
                        if d > threshold(sim, criteria) {
                            let t_obs = j.surface.contact_time_s.unwrap() + criteria.observe_after_contact_s;
                            j.extrapolated = Some(d + separating * (t_obs - sim.time_s).max(0.0));
                            j.stopped_early = true;
                            return Ok(true);
                        }
                    }
                }
            }
            Judgement::Separation => {
                if let Some(tc) = j.surface.contact_time_s {
                    let t = j.tracker.get_or_insert_with(|| {
                        let t = Tracker::new(sim, criteria.separation, tc);
                        // The cap, not the scene's end time, bounds a judged run.
                        sim.plan.time.end_time_s = sim.plan.time.end_time_s.max(tc + t.cap_s());
                        t
                    });
                    let at_cap = sim.time_s - tc >= t.cap_s() * (1.0 - 1e-12);
                    if sim.step % CHECK_EVERY == 0 || at_cap || sim.finished() {
                        j.verdict = t.check(sim);
                        if j.verdict != Verdict::Open && (criteria.early_stop || at_cap) {
                            j.stopped_early = !at_cap;
                            return Ok(true);
                        }
                    }
                }
            }
        }
        if sim.finished() {
            return Ok(true);
        }
        sim.step()?;
        Ok(false)
    }

    /// The state between two steps, for [`Judging::restore`].
    pub fn checkpoint(&self) -> JudgingCheckpoint {
        let judge = JudgeState {
            surface: self.judge.surface.clone(),
            tracker: self.judge.tracker.clone(),
            earlier_wall_s: self.judge.earlier_wall_s + self.start.elapsed().as_secs_f64(),
            ..self.judge
        };
        JudgingCheckpoint { sim: crate::sph::checkpoint::Checkpoint::of(&self.sim), criteria: self.criteria, judge }
    }

    /// Continue a judged impact of `plan` from `kept` (`path` names it in errors).
    pub fn restore(
        plan: Plan,
        kept: JudgingCheckpoint,
        path: &std::path::Path,
    ) -> Result<Self, crate::sph::checkpoint::CheckpointError> {
        let end = kept.sim.end_time_s;
        let mut sim = kept.sim.restore(plan, path)?;
        sim.plan.time.end_time_s = end;
        Ok(Judging { sim, criteria: kept.criteria, judge: kept.judge, start: Instant::now() })
    }

    /// The judged result, and the simulation in its final state.
    pub fn finish(self) -> (Simulation, ImpactResult) {
        let Judging { sim, criteria, judge, start } = self;
        let JudgeState { surface, tracker, verdict, extrapolated, stopped_early, earlier_wall_s } = judge;
        let speed = -sim.plan.bodies[PARTICLE].velocity_m_per_s[1];
        let threshold = threshold(&sim, &criteria);
        let n = sim.particles.len();
        let rebound = extrapolated.unwrap_or_else(|| surface.rebound_distance(&sim));
        let obs = observables::impact(&sim);
        let p = &sim.particles;
        let bonded_length_m = observables::bonded_length(&sim);
        let areas = observables::interface_areas(&sim);
        let surface_ids: Vec<usize> = p.bodies[PARTICLE].range.clone().filter(|&i| surface.ever[i]).collect();
        let interface_max_temperature_k =
            p.state.temperature.as_ref().map(|t| surface_ids.iter().map(|&i| t[i]).fold(f64::NEG_INFINITY, f64::max));
        let interface_max_plastic_strain =
            p.state.eps_p.as_ref().map_or(0.0, |e| surface_ids.iter().map(|&i| e[i]).fold(0.0, f64::max));
        let (_, v_p) = diagnostics::body_centre(&sim, PARTICLE);
        let outcome = match criteria.judgement {
            Judgement::ReboundDistance if rebound > threshold && bonded_length_m == 0.0 => Outcome::Rebounded,
            Judgement::ReboundDistance => Outcome::Deposited,
            Judgement::Separation => match verdict {
                Verdict::Rebounded => Outcome::Rebounded,
                Verdict::Deposited => Outcome::Deposited,
                Verdict::Detached => Outcome::Detached,
                Verdict::Undecided | Verdict::Open => Outcome::Undecided,
            },
        };
        let result = ImpactResult {
            speed_m_per_s: speed,
            outcome,
            rebound_distance_m: rebound,
            rebound_distance_extrapolated: extrapolated.is_some(),
            rebound_threshold_m: threshold,
            contact_time_s: surface.contact_time_s,
            observed_at_s: sim.time_s,
            stopped_early,
            restitution: v_p.y / speed,
            bonded_length_m,
            contact_area_m2: areas.map(|a| a.0),
            bonded_area_m2: areas.map(|a| a.1),
            bonded_fraction: areas.filter(|a| a.0 > 0.0).map(|a| a.1 / a.0),
            separation: tracker.as_ref().map(Tracker::budget),
            bonds: sim.bonds.as_ref().map(|b| b.counts),
            flattening_ratio: obs.flattening_ratio,
            height_ratio: obs.height_ratio,
            crater_depth_m: obs.crater_depth_m,
            interface_max_temperature_k,
            interface_max_plastic_strain,
            failed_particles: sim.particles.state.failed_count(),
            energy: diagnostics::energy(&sim),
            particles: n,
            steps: sim.step,
            wall_time_s: earlier_wall_s + start.elapsed().as_secs_f64(),
        };
        (sim, result)
    }
}

/// The seed judgement's rebound threshold (m): `threshold_spacings` particle spacings.
fn threshold(sim: &Simulation, criteria: &Criteria) -> f64 {
    criteria.threshold_spacings * sim.plan.bodies[PARTICLE].spacing_m
}
