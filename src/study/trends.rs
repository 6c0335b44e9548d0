//! Dykhuizen et al. (1999) trends, checked by a study over impact speed and particle size.
//!
//! The findings (`reference-data/dykhuizen1999_findings.toml`) are qualitative, so each check is
//! a stated inequality on the simulated shapes a fixed time after first contact:
//! - `crater_grows_with_speed`: crater depth strictly increases with speed (largest diameter);
//! - `splat_less_sensitive`: over the speed range, the relative change of splat width,
//!   (max − min)/mean, is smaller than that of crater depth;
//! - `linear_in_diameter`: splat width and crater depth over the diameter agree between the
//!   smallest and largest particle within 15 % (at the middle speed);
//! - `no_melting`: the peak temperature stays below the particle's melting temperature.

use super::StudyError;
use super::executor::{Executor, Local, Task, Work, states};
use super::impact::Criteria;
use super::observables::PARTICLE;
use crate::sph::Plan;
use serde::Serialize;

/// Shape of one case.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Case {
    pub speed_m_per_s: f64,
    pub diameter_m: f64,
    pub splat_width_m: f64,
    pub crater_depth_m: f64,
    pub crater_width_m: f64,
    pub flattening_ratio: f64,
    pub max_temperature_k: Option<f64>,
    pub melting_temperature_k: f64,
    pub wall_time_s: f64,
}

/// One checked finding.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Check {
    pub id: &'static str,
    pub held: bool,
    pub detail: String,
}

/// The trend study.
#[derive(Clone, Debug, Serialize)]
pub struct Trends {
    pub after_contact_s: f64,
    pub cases: Vec<Case>,
    pub checks: Vec<Check>,
}

/// Run every (speed, diameter) case built by `plan_for` on this machine (cases at once, one
/// thread each) and check the findings.
pub fn run(
    speeds: &[f64],
    diameters: &[f64],
    after_contact_s: f64,
    plan_for: &(dyn Fn(f64, f64) -> Plan + Sync),
) -> Result<Trends, StudyError> {
    let work = Work::PastContact { after_contact_s };
    let cases: Vec<((f64, f64), Task)> = grid(speeds, diameters)
        .into_iter()
        .map(|(v, d)| ((v, d), Task::from_plan(plan_for(v, d), work, Criteria::default())))
        .collect();
    run_on(&Local::default(), &cases, speeds, diameters)
}

/// The (speed, diameter) cases of the grid, diameters outermost.
pub fn grid(speeds: &[f64], diameters: &[f64]) -> Vec<(f64, f64)> {
    diameters.iter().flat_map(|&d| speeds.iter().map(move |&v| (v, d))).collect()
}

/// Run the cases (`((speed, diameter), task)` over [`grid`], every task a
/// `Work::PastContact`) as one batch on `executor` and check the findings.
pub fn run_on(
    executor: &dyn Executor,
    cases: &[((f64, f64), Task)],
    speeds: &[f64],
    diameters: &[f64],
) -> Result<Trends, StudyError> {
    let (after_contact_s, states) = states(executor, cases)?;
    let cases: Vec<Case> = states
        .into_iter()
        .map(|((v, d), task, s)| {
            let t = s.get("max_temperature_k");
            Case {
                speed_m_per_s: v,
                diameter_m: d,
                splat_width_m: s.get("flattening_ratio") * d,
                crater_depth_m: s.get("crater_depth_m"),
                crater_width_m: s.get("crater_width_m"),
                flattening_ratio: s.get("flattening_ratio"),
                max_temperature_k: (!t.is_nan()).then_some(t),
                melting_temperature_k: task.plan.bodies[PARTICLE].material.thermal.melting_temperature_k,
                wall_time_s: s.wall_time_s,
            }
        })
        .collect();
    Ok(Trends { after_contact_s, checks: check(&cases, speeds, diameters), cases })
}

fn check(cases: &[Case], speeds: &[f64], diameters: &[f64]) -> Vec<Check> {
    let d_max = diameters.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let d_min = diameters.iter().copied().fold(f64::INFINITY, f64::min);
    let at = |v: f64, d: f64| cases.iter().find(|c| c.speed_m_per_s == v && c.diameter_m == d).expect("case exists");
    let series: Vec<&Case> = speeds.iter().map(|&v| at(v, d_max)).collect();
    let depths: Vec<f64> = series.iter().map(|c| c.crater_depth_m).collect();
    let widths: Vec<f64> = series.iter().map(|c| c.splat_width_m).collect();
    let rel = |x: &[f64]| {
        let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        (hi - lo) / (x.iter().sum::<f64>() / x.len() as f64)
    };
    let mut out = vec![
        Check {
            id: "crater_grows_with_speed",
            held: depths.windows(2).all(|w| w[1] > w[0]),
            detail: format!(
                "crater depth at {speeds:?} m/s: {} µm",
                depths.iter().map(|d| format!("{:.3}", d * 1e6)).collect::<Vec<_>>().join(", ")
            ),
        },
        Check {
            id: "splat_less_sensitive",
            held: rel(&widths) < rel(&depths),
            detail: format!(
                "relative change over the speeds: splat width {:.3}, crater depth {:.3}",
                rel(&widths),
                rel(&depths)
            ),
        },
    ];
    if diameters.len() > 1 {
        let v_mid = speeds[speeds.len() / 2];
        let (small, large) = (at(v_mid, d_min), at(v_mid, d_max));
        let ratio_w = (small.splat_width_m / small.diameter_m) / (large.splat_width_m / large.diameter_m);
        let ratio_c = (small.crater_depth_m / small.diameter_m) / (large.crater_depth_m / large.diameter_m);
        out.push(Check {
            id: "linear_in_diameter",
            held: (ratio_w - 1.0).abs() < 0.15 && (ratio_c - 1.0).abs() < 0.15,
            detail: format!("at {v_mid} m/s, (length/D) small over large particle: splat width {ratio_w:.3}, crater depth {ratio_c:.3}"),
        });
    }
    let hottest = cases
        .iter()
        .filter_map(|c| c.max_temperature_k.map(|t| (t, c.melting_temperature_k)))
        .fold((0.0f64, 1.0f64), |a, b| if b.0 / b.1 > a.0 / a.1 { b } else { a });
    out.push(Check {
        id: "no_melting",
        held: hottest.0 < hottest.1,
        detail: format!("hottest case: {:.0} K against a melting temperature of {:.0} K", hottest.0, hottest.1),
    });
    out
}
