//! A study: a scene file resolved and validated once into everything the layers above need, each
//! section typed — the solver [`Plan`], the deposition [`Criteria`], the window search
//! [`WindowSettings`] — with the scene as written kept only as the base of variants.
//!
//! A variant (another speed, resolution, diameter, or a calibration point) is made by
//! [`Study::with`], which writes each value through the parameter table that validated the scene
//! (`params::set`: same paths, ranges and integer rule as a scene file and `--set`) and resolves
//! the result again; no value travels as text. A speed alone does not change the lattice, so
//! [`Study::plan_at_speed`] writes it into a copy of the plan without resolving (the plan equals
//! the one a resolve at that speed gives; `tests/suite/scenes.rs` checks it).
//!
//! Modules above `scene/` read a study, never the raw [`Scene`]: the `[calibration]` section is
//! checked here too (`calibration`), its targets handed over as written for `calibrate` to
//! resolve against the observables and the reference data.

use super::{SceneError, params, raw, resolve};
use crate::sph::plan::Plan;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Index of the particle body in a study's plan.
pub const PARTICLE: usize = 0;
/// Index of the substrate body in a study's plan.
pub const SUBSTRATE: usize = 1;

/// Which deposition judgement an impact is given (see `study::impact`).
#[derive(Clone, Copy, Debug, Default, Serialize, serde::Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Judgement {
    /// In physical units on the attached piece, run until decided (`study::separation`).
    #[default]
    Separation,
    /// The seed paper's: the rebound distance against a threshold in lattice spacings at a fixed
    /// time after contact (`study::impact`).
    ReboundDistance,
}

/// How an impact is judged (the scene's `[deposition]` section; see `study::impact`).
#[derive(Clone, Copy, Debug, Serialize, serde::Deserialize, PartialEq)]
pub struct Criteria {
    /// Which judgement decides the outcome.
    pub judgement: Judgement,
    /// Seed's judgement: time after first contact at which the rebound distance is taken (s).
    pub observe_after_contact_s: f64,
    /// Seed's judgement: rebound distance above which the particle counts as rebounded, in
    /// lattice spacings.
    pub threshold_spacings: f64,
    /// Separation judgement: its speed, bonded fraction and cap.
    pub separation: crate::study::separation::Settings,
    /// Stop as soon as a rebound is decided.
    pub early_stop: bool,
    /// Skip the free flight before contact exactly.
    pub skip_free_flight: bool,
}

impl Criteria {
    /// The criteria a `[deposition]` section gives.
    pub fn of(d: &raw::Deposition) -> Self {
        Criteria {
            judgement: d.judgement,
            observe_after_contact_s: d.observe_after_contact_s,
            threshold_spacings: d.rebound_threshold_spacings,
            separation: crate::study::separation::Settings {
                speed_m_per_s: d.separation_speed_m_per_s,
                min_bonded_fraction: d.min_bonded_fraction,
                cap_factor: d.cap_factor,
            },
            early_stop: d.early_stop,
            skip_free_flight: d.skip_free_flight,
        }
    }
}

impl Default for Criteria {
    /// The criteria of a scene without a `[deposition]` section.
    fn default() -> Self {
        Criteria::of(&raw::Deposition::default())
    }
}

/// The window search (the scene's `[window]` section; see `study::window`).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct WindowSettings {
    /// Lowest speed searched (m/s).
    pub from_m_per_s: f64,
    /// Highest speed searched (m/s).
    pub to_m_per_s: f64,
    /// Speeds of the bracketing scan, evenly spaced over the range.
    pub scan_points: usize,
    /// Half-width to which each end is bisected (m/s).
    pub tolerance_m_per_s: f64,
}

/// A scene resolved once: plan and study sections, typed (see the module header).
#[derive(Clone, Debug)]
pub struct Study {
    /// The study's name (the scene's `name`).
    pub name: String,
    /// The scene's description.
    pub description: String,
    /// The scene file (for messages and relative paths).
    pub path: PathBuf,
    /// The folder the materials were read from.
    pub data_dir: PathBuf,
    /// The resolved solver plan.
    pub plan: Plan,
    /// The deposition judgement.
    pub criteria: Criteria,
    /// The window search.
    pub window: WindowSettings,
    /// The `[calibration]` section, checked; `None` without one.
    pub calibration: Option<super::calibration::Section>,
    scene: raw::Scene,
}

impl Study {
    /// Read, override (`--set`), validate and resolve a scene file.
    pub fn load(path: &Path, overrides: &[String], data_dir: &Path) -> Result<Study, SceneError> {
        Study::from_scene(super::load(path, overrides)?, path, data_dir)
    }

    /// Validate and resolve a parsed scene (`path` names it in messages).
    pub fn from_scene(scene: raw::Scene, path: &Path, data_dir: &Path) -> Result<Study, SceneError> {
        let plan = resolve(&scene, path, data_dir)?;
        let d = &scene.deposition;
        let w = &scene.window;
        Ok(Study {
            name: scene.name.clone(),
            description: scene.description.clone(),
            path: path.to_path_buf(),
            data_dir: data_dir.to_path_buf(),
            plan,
            criteria: Criteria::of(d),
            window: WindowSettings {
                from_m_per_s: w.from_m_per_s,
                to_m_per_s: w.to_m_per_s,
                scan_points: w.scan_points as usize,
                tolerance_m_per_s: w.tolerance_m_per_s,
            },
            calibration: scene
                .calibration
                .as_ref()
                .map(|c| super::calibration::resolve(c, &scene, path))
                .transpose()?,
            scene,
        })
    }

    /// The study with the values at dotted scene paths changed (e.g.
    /// `("resolution.particles_per_diameter", 20.0)`, `("materials.cu.johnson_cook.a_pa", 9e7)`),
    /// validated and resolved again. An error names the scene file and the path.
    pub fn with(&self, values: &[(&str, f64)]) -> Result<Study, SceneError> {
        let mut scene = self.scene.clone();
        for &(key, value) in values {
            params::set(&mut scene, key, value).map_err(|message| SceneError::Invalid {
                path: self.path.clone(),
                field: key.to_string(),
                message,
            })?;
        }
        Study::from_scene(scene, &self.path, &self.data_dir)
    }

    /// The plan at impact speed `speed` (m/s, towards the substrate), range-checked like
    /// `particle.velocity_m_per_s`.
    pub fn plan_at_speed(&self, speed: f64) -> Result<Plan, SceneError> {
        let (min, max) = params::settable(&self.scene, "particle.velocity_m_per_s").expect("always settable");
        if !(speed >= min && speed <= max) {
            return Err(SceneError::Invalid {
                path: self.path.clone(),
                field: "particle.velocity_m_per_s".into(),
                message: format!("{speed} is out of range: the impact speed must lie in [{min:e}, {max:e}] m/s"),
            });
        }
        let mut plan = self.plan.clone();
        plan.bodies[PARTICLE].velocity_m_per_s = [0.0, -speed];
        Ok(plan)
    }

    /// Lattice cells across the particle.
    pub fn particles_per_diameter(&self) -> u32 {
        self.scene.resolution.particles_per_diameter
    }

    /// The scene as written, with `--set` and [`Study::with`] values applied: what resolves to
    /// this study again ([`Study::from_scene`]).
    pub fn scene(&self) -> &raw::Scene {
        &self.scene
    }

    /// The cohesive zone, if any.
    pub fn cohesive_zone(&self) -> Option<crate::sph::plan::CohesiveZone> {
        self.plan.contact.and_then(|c| c.cohesive_zone)
    }

    /// Bounds of the value at dotted `key` if this study can take it (see `params::settable`).
    pub fn settable(&self, key: &str) -> Result<(f64, f64), String> {
        params::settable(&self.scene, key)
    }
}
