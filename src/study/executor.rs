//! The one seam every batch of independent judged impacts goes through: a window scan and each
//! bisection round, a sweep, and the window searches and judged targets of a calibration.
//!
//! A batch is a list of [`Task`]s; an [`Executor`] judges them and hands the results back in task
//! order. Two executors: [`Local`] (rayon on this machine, the default) and
//! [`super::slurm::Slurm`] (job arrays on a cluster). Both run the same judged impact
//! ([`impact::run`]) on the same plan, so the answers are the same, bit for bit but for wall
//! times (tested).
//!
//! A task carries its plan (what a local executor runs) and a [`Recipe`]: how another process
//! rebuilds that plan, namely the scene as resolved input (after `--set` and every variant value)
//! with its paths, the speed and the criteria, plus a hash of the plan's key. A worker resolves
//! the recipe again and refuses a plan whose key hashes differently (a scene or material file
//! edited while the batch waited). Why not the plan itself: the plan is `Serialize` only and
//! leaves out its lattice; the recipe is small and its resolution is the one the driver did.

use super::StudyError;
use super::impact::{self, Criteria, ImpactResult};
use crate::scene::{Study, raw};
use crate::sph::Plan;
use crate::sph::plan::{fnv1a, plan_key};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// One judged impact: the plan at its speed, its criteria, and its recipe for other processes.
#[derive(Clone, Debug)]
pub struct Task {
    pub plan: Plan,
    pub criteria: Criteria,
    pub recipe: Recipe,
}

/// How a worker rebuilds a task's plan (see the module header).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Recipe {
    /// The scene as resolved input.
    pub scene: raw::Scene,
    /// The scene file it came from (relative paths inside it are anchored there).
    pub scene_path: PathBuf,
    /// The folder with `materials/`.
    pub data_dir: PathBuf,
    /// Impact speed (m/s).
    pub speed_m_per_s: f64,
    pub criteria: Criteria,
    /// FNV-1a hash of [`plan_key`] of the plan the driver resolved.
    pub plan_hash: u64,
}

impl Task {
    /// The impact of `study` at `speed` (m/s), judged by the study's criteria.
    pub fn at_speed(study: &Study, speed: f64) -> Result<Task, crate::scene::SceneError> {
        let plan = study.plan_at_speed(speed)?;
        let recipe = Recipe {
            scene: study.scene().clone(),
            scene_path: absolute(&study.path),
            data_dir: absolute(&study.data_dir),
            speed_m_per_s: speed,
            criteria: study.criteria,
            plan_hash: fnv1a(&plan_key(&plan)),
        };
        Ok(Task { plan, criteria: study.criteria, recipe })
    }

    /// The impact speed (m/s).
    pub fn speed(&self) -> f64 {
        self.recipe.speed_m_per_s
    }

    /// Judge it here, on a pool of `threads` threads (results do not depend on the count).
    pub fn run_here(&self, threads: usize) -> Result<ImpactResult, StudyError> {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool builds");
        pool.install(|| impact::run(self.plan.clone(), &self.criteria))
            .map_err(|error| StudyError::Simulation { speed_m_per_s: self.speed(), error })
    }
}

impl Recipe {
    /// The plan again, refused (with the reason) when it is not the one the driver resolved.
    pub fn plan(&self) -> Result<Plan, String> {
        let study =
            Study::from_scene(self.scene.clone(), &self.scene_path, &self.data_dir).map_err(|e| e.to_string())?;
        let plan = study.plan_at_speed(self.speed_m_per_s).map_err(|e| e.to_string())?;
        let found = fnv1a(&plan_key(&plan));
        if found != self.plan_hash {
            return Err(format!(
                "the scene resolves to another plan here (hash {found:016x}, the driver's {:016x}): a scene or material file under {} changed after the task was written",
                self.plan_hash,
                self.data_dir.display()
            ));
        }
        Ok(plan)
    }

    /// The name of the task's files: a hash of the whole recipe, so a batch written again (a
    /// driver restarted on the same work folder) finds the results it already has.
    pub fn id(&self) -> String {
        format!("{:016x}", fnv1a(&serde_json::to_string(self).expect("recipe serialises")))
    }
}

fn absolute(p: &std::path::Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// Where the judged impacts of a batch run.
pub trait Executor: Sync {
    /// Judge every task; the results in task order. `progress` is told of each finished one.
    fn impacts(
        &self,
        tasks: &[Task],
        progress: &(dyn Fn(&ImpactResult) + Sync),
    ) -> Result<Vec<ImpactResult>, StudyError>;

    /// A name for messages and records (`local`, `slurm`).
    fn name(&self) -> &'static str;
}

/// The tasks of a batch at once on this machine's rayon pool, each on a pool of one thread
/// (`across`, the default), or one after another on all threads.
#[derive(Clone, Copy, Debug)]
pub struct Local {
    pub across: bool,
}

impl Default for Local {
    fn default() -> Self {
        Local { across: true }
    }
}

impl Executor for Local {
    fn impacts(
        &self,
        tasks: &[Task],
        progress: &(dyn Fn(&ImpactResult) + Sync),
    ) -> Result<Vec<ImpactResult>, StudyError> {
        let one = |t: &Task, threads: usize| {
            let r = t.run_here(threads)?;
            progress(&r);
            Ok(r)
        };
        if self.across {
            tasks.par_iter().map(|t| one(t, 1)).collect()
        } else {
            tasks.iter().map(|t| one(t, rayon::current_num_threads())).collect()
        }
    }

    fn name(&self) -> &'static str {
        "local"
    }
}
