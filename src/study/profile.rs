//! Shape profiles: digitised boundaries of a deformed particle or crater (format in
//! `reference-data/profiles/README.md`), a validating loader, and the comparison of a simulated
//! state with a profile.
//!
//! The simulated boundary is the set of surface particles of a body: those with fewer than 80 % of
//! the same-body neighbours (within 2h) that an interior lattice particle has. It lies about half a
//! spacing inside the material boundary; the comparison reports that offset as
//! `boundary_offset_over_d` so a reader can judge distances against it.

use super::observables::{self, PARTICLE, SUBSTRATE};
use crate::scene::SceneError;
use crate::sph::Simulation;
use crate::sph::tensor::Vec2;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Which body a profile outlines.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ProfileBody {
    Particle,
    Substrate,
}

/// How a profile's points were obtained (a bad name is refused at parse time with the allowed
/// ones).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Obtained {
    Digitised,
    Copied,
    /// Made by this solver: for tests only.
    Synthetic,
}

/// A profile file as written.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    pub source: String,
    pub citation: String,
    pub figure: String,
    /// Time after first contact (s).
    pub time_s: f64,
    pub body: ProfileBody,
    /// How the points were obtained: digitised, copied, or synthetic (tests only).
    pub obtained: Obtained,
    /// Particle diameter of the reference (m).
    pub diameter_m: f64,
    /// Boundary points (x/D, y/D), origin at the impact point on the initial surface, y up.
    pub points: Vec<[f64; 2]>,
}

fn invalid(path: &Path, field: &str, message: impl Into<String>) -> SceneError {
    SceneError::Invalid { path: path.to_path_buf(), field: field.to_string(), message: message.into() }
}

/// Read and validate a profile file.
pub fn load(path: &Path) -> Result<Profile, SceneError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| SceneError::Io { path: path.to_path_buf(), message: e.to_string() })?;
    let p: Profile =
        toml::from_str(&text).map_err(|e| SceneError::Parse { path: path.to_path_buf(), message: e.to_string() })?;
    if p.points.len() < 3 {
        return Err(invalid(path, "points", format!("{} points; at least 3 are needed", p.points.len())));
    }
    if let Some(k) = p
        .points
        .iter()
        .position(|q| !(q[0].is_finite() && q[1].is_finite() && q[0].abs() <= 20.0 && q[1].abs() <= 20.0))
    {
        return Err(invalid(
            path,
            "points",
            format!("point {k} is not finite or lies beyond ±20 D (allowed [-20, 20])"),
        ));
    }
    if !(p.time_s >= 0.0 && p.time_s.is_finite()) {
        return Err(invalid(path, "time_s", format!("{} s: must be ≥ 0", p.time_s)));
    }
    if !(p.diameter_m > 0.0 && p.diameter_m < 1e-2) {
        return Err(invalid(path, "diameter_m", format!("{} m: allowed (0, 1e-2)", p.diameter_m)));
    }
    Ok(p)
}

/// Surface particles of `body` (attached ones only), in units of the particle diameter `d`.
pub fn boundary(sim: &Simulation, body: usize, d: f64) -> Vec<Vec2> {
    let p = &sim.particles;
    let keep = observables::attached(sim, body);
    let list = &sim.neighbours.same;
    let support = sim.kernel.support();
    let dp = p.bodies[body].spacing_m;
    let reach = (support / dp).floor() as i64;
    let interior = (-reach..=reach)
        .flat_map(|a| (-reach..=reach).map(move |b| (a, b)))
        .filter(|&(a, b)| (a, b) != (0, 0) && ((a * a + b * b) as f64).sqrt() * dp <= support)
        .count();
    p.bodies[body]
        .range
        .clone()
        .filter(|&i| keep[i])
        .filter(|&i| {
            let n =
                list.range(i).filter(|&k| (p.state.x[i] - p.state.x[list.j()[k] as usize]).norm() <= support).count();
            (n as f64) < 0.8 * interior as f64
        })
        .map(|i| p.state.x[i] / d)
        .collect()
}

/// A simulated state against a profile.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Comparison {
    /// Mean over profile points of the distance to the nearest simulated boundary particle (in D).
    pub mean_distance_over_d: f64,
    /// Largest such distance (in D).
    pub max_distance_over_d: f64,
    /// Half a lattice spacing in D: how far inside the material the particle boundary lies.
    pub boundary_offset_over_d: f64,
    /// Width and height of the profile and of the simulated boundary (in D).
    pub width_reference: f64,
    pub width_simulated: f64,
    pub height_reference: f64,
    pub height_simulated: f64,
    pub points: usize,
}

fn extent(points: &[Vec2]) -> (f64, f64) {
    let (mut lo, mut hi) = (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY));
    for q in points {
        lo = lo.inf(q);
        hi = hi.sup(q);
    }
    (hi.x - lo.x, hi.y - lo.y)
}

/// Compare the current state of `sim` (particle diameter `d`, m) with `profile`.
pub fn compare(sim: &Simulation, profile: &Profile, d: f64) -> Comparison {
    let body = match profile.body {
        ProfileBody::Particle => PARTICLE,
        ProfileBody::Substrate => SUBSTRATE,
    };
    let sim_boundary = boundary(sim, body, d);
    let reference: Vec<Vec2> = profile.points.iter().map(|q| Vec2::new(q[0], q[1])).collect();
    let distances: Vec<f64> =
        reference.iter().map(|q| sim_boundary.iter().map(|b| (b - q).norm()).fold(f64::INFINITY, f64::min)).collect();
    let (w_ref, h_ref) = extent(&reference);
    let (w_sim, h_sim) = extent(&sim_boundary);
    let dp = sim.particles.bodies[body].spacing_m;
    Comparison {
        mean_distance_over_d: distances.iter().sum::<f64>() / distances.len() as f64,
        max_distance_over_d: distances.iter().copied().fold(0.0, f64::max),
        boundary_offset_over_d: 0.5 * dp / d,
        width_reference: w_ref,
        width_simulated: w_sim + dp / d,
        height_reference: h_ref,
        height_simulated: h_sim + dp / d,
        points: reference.len(),
    }
}
