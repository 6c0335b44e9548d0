//! The calibration report: calibration.json (everything), iterations.csv (best cost and values
//! after each iteration of each start), a Markdown page with the target, fitted-parameter,
//! sensitivity and start tables (polars, fixed precision), and two figures: cost against
//! iteration and the parameter traces in normalised coordinates.

use super::{ReportError, figures, markdown_table_with};
use crate::calibrate::{Calibrated, Solver};
use crate::output;
use crate::study::table::{float_column, write_csv};
use polars::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// One calibration run as written to calibration.json.
#[derive(Clone, Debug, Serialize)]
pub struct CalibrationRun {
    /// Study file, as given.
    pub study: String,
    pub name: String,
    pub description: String,
    pub particles_per_diameter: u32,
    pub wall_time_s: f64,
    pub version: String,
    pub result: Calibrated,
}

fn strings(name: &str, v: Vec<String>) -> Column {
    Column::new(name.into(), v)
}

fn other(e: impl std::fmt::Display) -> ReportError {
    ReportError::Other(e.to_string())
}

/// The iteration log: start, iteration, best cost, then one column per parameter (its path).
pub fn iterations_table(c: &Calibrated) -> PolarsResult<DataFrame> {
    let mut cols = vec![
        float_column("start", &c.log, |r| r.start as f64),
        float_column("iteration", &c.log, |r| r.iteration as f64),
        float_column("cost", &c.log, |r| r.cost),
    ];
    for (k, p) in c.parameters.iter().enumerate() {
        cols.push(float_column(&p.path, &c.log, |r| r.values[k]));
    }
    DataFrame::new_infer_height(cols)
}

/// Observable, speed, target, simulated at the best point, weight, source.
pub fn targets_table(c: &Calibrated) -> PolarsResult<DataFrame> {
    let t = &c.targets;
    let mut observable: Vec<String> = t.iter().map(|t| serde_plain(&t.observable)).collect();
    let mut speed: Vec<f64> = t.iter().map(|t| t.speed_m_per_s.unwrap_or(f64::NAN)).collect();
    let mut value: Vec<f64> = t.iter().map(|t| t.value).collect();
    let mut weight: Vec<f64> = t.iter().map(|t| t.weight).collect();
    let mut source: Vec<String> = t.iter().map(|t| t.source.clone()).collect();
    if c.simulated.len() > t.len() {
        observable.push("missing_window_margin".into());
        speed.push(f64::NAN);
        value.push(0.0);
        weight.push(1.0);
        source.push("0 once any speed deposits (see the calibrate module)".into());
    }
    DataFrame::new_infer_height(vec![
        strings("observable", observable),
        Column::new("speed_m_per_s".into(), speed),
        Column::new("target".into(), value),
        Column::new("simulated_at_best".into(), c.simulated.clone()),
        Column::new("weight".into(), weight),
        strings("source", source),
    ])
}

/// Parameter, start, best, linearised 68 % half-width, bounds and scale.
pub fn fitted_table(c: &Calibrated) -> PolarsResult<DataFrame> {
    let p = &c.parameters;
    let interval: Vec<f64> = match &c.intervals {
        Some(i) => i.clone(),
        None => vec![f64::NAN; p.len()],
    };
    DataFrame::new_infer_height(vec![
        strings("parameter", p.iter().map(|p| p.path.clone()).collect()),
        float_column("start", p, |p| p.start),
        Column::new("best".into(), c.best.clone()),
        Column::new("half_width_68".into(), interval),
        float_column("min", p, |p| p.min),
        float_column("max", p, |p| p.max),
        strings("scale", p.iter().map(|p| if p.log { "log" } else { "linear" }.to_string()).collect()),
    ])
}

/// One-at-a-time sensitivity: change of cost at −5 % and +5 % of each range.
pub fn sensitivity_table(c: &Calibrated) -> PolarsResult<DataFrame> {
    let s = &c.sensitivity;
    DataFrame::new_infer_height(vec![
        strings("parameter", s.iter().map(|s| s.0.clone()).collect()),
        float_column("dcost_minus_5pct", s, |s| s.1),
        float_column("dcost_plus_5pct", s, |s| s.2),
    ])
}

fn serde_plain<T: Serialize>(v: &T) -> String {
    serde_json::to_value(v).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// Scientific notation with 5 significant digits, for values spanning decades.
fn sci(df: &DataFrame) -> String {
    markdown_table_with(df, |v| format!("{v:.4e}"))
}

/// The calibration page.
pub fn calibration_page(run: &CalibrationRun) -> String {
    let c = &run.result;
    let mut s = String::new();
    let _ = writeln!(s, "# Calibration: {}\n\n{}\n", run.name, run.description);
    let solver = match c.solver {
        Solver::NelderMead { multi_start: 0 } => "Nelder–Mead (argmin) from the stated start".to_string(),
        Solver::NelderMead { multi_start } => {
            format!("Nelder–Mead (argmin) from the stated start and {multi_start} Halton points (multi-start)")
        }
        Solver::ParticleSwarm { particles, seed } => {
            format!("particle swarm (argmin), {particles} particles, seed {seed}")
        }
    };
    let _ = writeln!(
        s,
        "Study `{}`; solver: {solver}; {} particles across the diameter; {} iterations in all; {} evaluations over {} distinct simulations, which cost {:.0} s of wall time when they were run; this time {} were run and {} answers taken from the cache, in {:.0} s; code {}.\n",
        run.study,
        run.particles_per_diameter,
        c.iterations,
        c.stats.evaluations,
        c.stats.simulations,
        c.stats.simulation_wall_s,
        c.stats.runs,
        c.stats.cache_hits,
        run.wall_time_s,
        run.version
    );
    if c.targets.iter().any(|t| t.source.to_lowercase().contains("synthetic")) {
        let _ = writeln!(
            s,
            "**Targets marked synthetic were made by this solver at known parameter values: they test the calibration; they are not measurements.**\n"
        );
    }
    let _ = writeln!(s, "Best cost Σ w r² = {:.4e}.\n\n## Targets\n", c.cost);
    s.push_str(&targets_table(c).map(|d| sci(&d)).unwrap_or_default());
    let _ = writeln!(s, "\n## Fitted parameters (± linearised 68 % half-width)\n");
    s.push_str(&fitted_table(c).map(|d| sci(&d)).unwrap_or_default());
    if c.warnings.is_empty() {
        let _ = writeln!(s, "\nNo warnings: JᵀJ is well conditioned at the best point.");
    } else {
        let _ = writeln!(s, "\nWarnings:\n");
        for w in &c.warnings {
            let _ = writeln!(s, "- {w}");
        }
    }
    let _ = writeln!(s, "\n## Sensitivity (one at a time, ±5 % of each range)\n");
    s.push_str(&sensitivity_table(c).map(|d| sci(&d)).unwrap_or_default());
    if c.starts.len() > 1 {
        let _ = writeln!(s, "\n## Starts\n\n| start | point (normalised) | cost reached |\n|---|---|---|");
        for (k, (u, cost)) in c.starts.iter().enumerate() {
            let u: Vec<String> = u.iter().map(|x| format!("{x:.3}")).collect();
            let _ = writeln!(s, "| {k} | ({}) | {cost:.4e} |", u.join(", "));
        }
    }
    let _ = writeln!(
        s,
        "\n![cost against iteration](cost.png)\n\n![parameter traces](traces.png)\n\nThe iteration log is in `iterations.csv`, everything in `calibration.json`."
    );
    s
}

/// Write calibration.json, iterations.csv, README.md and the two figures into `dir`.
pub fn write(dir: &Path, run: &CalibrationRun) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(other)?;
    output::write_json(&dir.join("calibration.json"), run)?;
    let mut df = iterations_table(&run.result).map_err(other)?;
    write_csv(&mut df, &dir.join("iterations.csv"), 9).map_err(other)?;
    std::fs::write(dir.join("README.md"), calibration_page(run)).map_err(other)?;
    let c = &run.result;
    let starts = c.log.iter().map(|r| r.start).max().map_or(0, |m| m + 1);
    let cost: Vec<(String, Vec<(f64, f64)>)> = (0..starts)
        .map(|s| {
            let pts = c
                .log
                .iter()
                .filter(|r| r.start == s && r.cost > 0.0)
                .map(|r| (r.iteration as f64, r.cost.log10()))
                .collect();
            (format!("start {s}"), pts)
        })
        .collect();
    let mut traces = Vec::new();
    for (k, p) in c.parameters.iter().enumerate() {
        for s in 0..starts {
            let pts = c
                .log
                .iter()
                .filter(|r| r.start == s)
                .map(|r| (r.iteration as f64, p.coordinate(r.values[k])))
                .collect();
            traces.push((format!("{} (start {s})", p.path), pts));
        }
    }
    let fig = |e: Box<dyn std::error::Error>| ReportError::Other(format!("figure: {e}"));
    let x = "iteration";
    let title = format!("{}: best cost", run.name);
    figures::line_figure(&dir.join("cost"), (900, 600), &title, x, "log10 of best cost Σ w r²", &cost).map_err(fig)?;
    let title = format!("{}: parameter traces", run.name);
    let y = "normalised coordinate in [min, max] (log or linear)";
    figures::line_figure(&dir.join("traces"), (900, 600), &title, x, y, &traces).map_err(fig)?;
    Ok(())
}
