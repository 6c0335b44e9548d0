//! Checkpoint and restart: the whole evolving state of a [`Simulation`] at a step boundary, so
//! that a run continued from it takes the same steps, bit for bit, as one that never stopped.
//!
//! What is kept: the integrated fields (x, v, ρ, e, s, ε_p, T), pressure and sound speed, the
//! positions the neighbour lists were built at (the lists are rebuilt from them: the build is a
//! pure function of positions), the bond history, the counters, the energy ledger, the
//! invariant extremes, time, step and last Δt. What is not: what the plan fixes (masses, bodies,
//! constants, the energy at t = 0, which [`Simulation::new`] computes again from the same plan)
//! and the scratch of a step (the saved state and the workspace are overwritten before they are
//! read in the next step, and so are the rates under the midpoint rule; the leapfrog's rates of
//! the last evaluation are read by the next step's first kick, so they are kept). No random numbers are drawn anywhere, so there is no
//! generator state to keep.
//!
//! A checkpoint names its plan by a hash of [`plan_key`] with the end time left out (a finished
//! run may be continued to a later end time); restoring it onto another plan is refused.
//! Encoding: a header line, then the state in CBOR (RFC 8949, `ciborium`): self-describing, so
//! serde's optional fields work, and floats exact, infinities and NaN included (JSON has neither).

use super::body::State;
use super::contact::cohesive_zone::BondHistory;
use super::integrate::{EnergyLedger, Invariants, Simulation};
use super::passes::Rates;
use super::plan::{Plan, fnv1a, plan_key};
use super::tensor::Vec2;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// First line of every checkpoint file (and of the Slurm executor's result files).
const MAGIC: &[u8] = b"coldspray binary state\n";
/// Version of the encoding below; bumped when [`Checkpoint`] changes.
pub const FORMAT: u32 = 1;

/// The evolving state of a simulation at a step boundary (see the module header).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Checkpoint {
    pub format: u32,
    /// FNV-1a hash of the plan's key with the end time set to zero.
    pub plan_hash: u64,
    /// The plan's end time when the checkpoint was written (s); a judged impact extends it to its
    /// decision cap, and a restart of such a run puts it back.
    pub end_time_s: f64,
    pub time_s: f64,
    pub step: u64,
    pub last_dt_s: f64,
    state: State,
    p: Vec<f64>,
    c: Vec<f64>,
    x_at_build: Vec<Vec2>,
    bonds: Option<BondHistory>,
    /// Runs of each pass, by name.
    passes: Vec<(String, u64)>,
    same_pair_visits: u64,
    cross_pair_visits: u64,
    neighbour_builds: u64,
    max_tensile_fraction: f64,
    coasted_s: f64,
    axis_guard_hits: u64,
    ledger: EnergyLedger,
    invariants: Invariants,
    /// Leapfrog: the rates of the last evaluation, f_n (absent under the midpoint rule and
    /// before a leapfrog's first step).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rates: Option<Rates>,
}

/// Why a checkpoint cannot be written or used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{}: {source}", path.display())]
    Io { path: std::path::PathBuf, source: std::io::Error },
    #[error("{}: {message}", path.display())]
    Invalid { path: std::path::PathBuf, message: String },
    #[error(
        "checkpoint {}: it was written for another plan (plan hash {found:016x}, this scene resolves to {expected:016x}); restart with the scene and --set values of the run that wrote it",
        path.display()
    )]
    OtherPlan { path: std::path::PathBuf, found: u64, expected: u64 },
}

/// The hash a checkpoint names its plan by: [`plan_key`] with the end time set to zero.
pub fn plan_hash(plan: &Plan) -> u64 {
    let mut p = plan.clone();
    p.time.end_time_s = 0.0;
    fnv1a(&plan_key(&p))
}

impl Checkpoint {
    /// The state of `sim` now.
    pub fn of(sim: &Simulation) -> Checkpoint {
        let p = &sim.particles;
        let k = &sim.counters;
        Checkpoint {
            format: FORMAT,
            plan_hash: plan_hash(&sim.plan),
            end_time_s: sim.plan.time.end_time_s,
            time_s: sim.time_s,
            step: sim.step,
            last_dt_s: sim.last_dt_s,
            state: p.state.clone(),
            p: p.p.clone(),
            c: p.c.clone(),
            x_at_build: sim.x_at_build.clone(),
            bonds: sim.bonds.as_ref().map(|b| b.history()),
            passes: k.passes.iter().map(|(name, n)| (name.to_string(), *n)).collect(),
            same_pair_visits: k.same_pair_visits,
            cross_pair_visits: k.cross_pair_visits,
            neighbour_builds: k.neighbour_builds,
            max_tensile_fraction: k.max_tensile_fraction,
            coasted_s: k.coasted_s,
            axis_guard_hits: k.axis_guard_hits,
            ledger: sim.ledger,
            invariants: sim.invariants,
            rates: sim.rates_fresh.then(|| sim.rates.clone()),
        }
    }

    /// A simulation of `plan` in the state of this checkpoint (`path` names the checkpoint in
    /// errors). The plan's end time is kept; set `sim.plan.time.end_time_s` to
    /// [`Checkpoint::end_time_s`] to continue to the original one.
    pub fn restore(self, plan: Plan, path: &Path) -> Result<Simulation, CheckpointError> {
        if self.format != FORMAT {
            return Err(CheckpointError::Invalid {
                path: path.to_path_buf(),
                message: format!("checkpoint format {} (this build reads {FORMAT})", self.format),
            });
        }
        let expected = plan_hash(&plan);
        if self.plan_hash != expected {
            return Err(CheckpointError::OtherPlan { path: path.to_path_buf(), found: self.plan_hash, expected });
        }
        let invalid = |message: String| CheckpointError::Invalid { path: path.to_path_buf(), message };
        let names = plan.passes();
        let mut sim = Simulation::new(plan);
        let n = sim.particles.len();
        if self.state.x.len() != n || self.x_at_build.len() != n {
            return Err(invalid(format!("{} particles in the checkpoint, {n} in the plan", self.state.x.len())));
        }
        let mut passes = std::collections::BTreeMap::new();
        for (name, count) in self.passes {
            let known = names.iter().find(|k| **k == name).ok_or_else(|| invalid(format!("unknown pass `{name}`")))?;
            passes.insert(*known, count);
        }
        // The lists are rebuilt where they were last built, then the state put back.
        sim.particles.state.x.clone_from(&self.x_at_build);
        sim.rebuild_neighbours();
        sim.particles.state = self.state;
        sim.particles.p = self.p;
        sim.particles.c = self.c;
        if let (Some(bonds), Some(history)) = (sim.bonds.as_mut(), self.bonds) {
            bonds.restore(history);
        }
        let k = &mut sim.counters;
        k.passes = passes;
        k.same_pair_visits = self.same_pair_visits;
        k.cross_pair_visits = self.cross_pair_visits;
        k.neighbour_builds = self.neighbour_builds;
        k.max_tensile_fraction = self.max_tensile_fraction;
        k.coasted_s = self.coasted_s;
        k.axis_guard_hits = self.axis_guard_hits;
        sim.ledger = self.ledger;
        sim.invariants = self.invariants;
        sim.time_s = self.time_s;
        sim.step = self.step;
        sim.last_dt_s = self.last_dt_s;
        if let Some(rates) = self.rates {
            if rates.dv_dt.len() != n {
                return Err(invalid(format!(
                    "rates of {} particles in the checkpoint, {n} in the plan",
                    rates.dv_dt.len()
                )));
            }
            sim.rates = rates;
            sim.rates_fresh = true;
        }
        Ok(sim)
    }
}

/// Encode `value` with its header (see the module header).
pub fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    let mut bytes = MAGIC.to_vec();
    ciborium::into_writer(value, &mut bytes).expect("state encodes into memory");
    bytes
}

/// Decode what [`encode`] wrote (`path` names it in errors).
pub fn decode<T: for<'de> Deserialize<'de>>(bytes: &[u8], path: &Path) -> Result<T, CheckpointError> {
    let invalid = |message: String| CheckpointError::Invalid { path: path.to_path_buf(), message };
    let body = bytes.strip_prefix(MAGIC).ok_or_else(|| invalid("not a coldspray checkpoint or result file".into()))?;
    let mut reader = body;
    let value = ciborium::from_reader(&mut reader)
        .map_err(|e| invalid(format!("unreadable checkpoint (written by another version?): {e}")))?;
    if !reader.is_empty() {
        return Err(invalid(format!("{} bytes after the checkpoint", reader.len())));
    }
    Ok(value)
}

/// Write `value` to `path` atomically: to a temporary file beside it, then renamed over it, so a
/// run killed while writing leaves the previous checkpoint intact.
pub fn write<T: Serialize>(path: &Path, value: &T) -> Result<(), CheckpointError> {
    let tmp = path.with_extension("tmp");
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| CheckpointError::Io { path: p, source }
    };
    std::fs::write(&tmp, encode(value)).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io(path))
}

/// Read what [`write`] wrote.
pub fn read<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io { path: path.to_path_buf(), source })?;
    decode(&bytes, path)
}
