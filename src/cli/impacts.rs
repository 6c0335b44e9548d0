//! Commands that judge impacts of one study: `window` (the deposition window), `sweep` (a list
//! of speeds), `compare` (shape against a profile) and `shortcuts` (what each shortcut saves).

use super::{CliError, ExecutorArgs, OutArgs, Parallelism, SceneArgs, input, report_impact, spinner};
use crate::output;
use crate::study::executor::Task;
use crate::study::impact::{self, ImpactResult};
use crate::study::{bisect, slurm, table, window};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// The deposition window: window.json and evaluations.csv.
pub fn window(args: &SceneArgs, out: &OutArgs, executor: &ExecutorArgs, quiet: bool) -> Result<(), CliError> {
    let study = args.study()?;
    let executor = executor.executor(&study.name, Parallelism::Across)?;
    let dir = out.prepare(&study.name, "window", &["window.json", "evaluations.csv"])?;
    let start = Instant::now();
    let bar = spinner(quiet, "searching the deposition window");
    let result = window::run_on(&study, executor.as_ref(), &|r| report_impact(&bar, r));
    bar.finish_and_clear();
    let w = result?;
    // The same window.json as `report` writes.
    let file = window::file(&study, &w, start.elapsed().as_secs_f64());
    output::write_json(&dir.join("window.json"), &file)?;
    write_table(&dir.join("evaluations.csv"), None, None, &w.evaluations)?;
    let show =
        |v: Option<f64>| v.map_or("none in range".to_string(), |v| format!("{v:.1} ± {:.1} m/s", w.tolerance_m_per_s));
    eprintln!(
        "{}: v_cr = {}, v_max = {} ({} runs, {:.0} s); results in {}",
        study.name,
        show(w.v_cr_m_per_s),
        show(w.v_max_m_per_s),
        w.evaluations.len(),
        file.wall_time_s,
        dir.display()
    );
    for n in &w.notes {
        eprintln!("note: {n}");
    }
    Ok(())
}

/// Bisection of the outcome over one scene value: bisect.json and evaluations.csv (the impact
/// table with the value in a first column named by the parameter's path).
pub fn bisect(
    args: &SceneArgs,
    settings: &bisect::Settings,
    out: &OutArgs,
    executor: &ExecutorArgs,
    quiet: bool,
) -> Result<(), CliError> {
    let study = args.study()?;
    settings.check(&study)?;
    let executor = executor.executor(&study.name, Parallelism::Across)?;
    let dir = out.prepare(&study.name, "bisect", &["bisect.json", "evaluations.csv"])?;
    let start = Instant::now();
    let bar = spinner(quiet, &format!("bisecting {} at {} m/s", settings.parameter, settings.speed_m_per_s));
    let result = bisect::run_on(&study, settings, executor.as_ref(), &|v, r| {
        super::say(
            &bar,
            format!("  {} = {v}: {:?}, {} steps, {:.1} s", settings.parameter, r.outcome, r.steps, r.wall_time_s),
        )
    });
    bar.finish_and_clear();
    let b = result?;
    let file = bisect::file(&study, settings, &b, start.elapsed().as_secs_f64());
    output::write_json(&dir.join("bisect.json"), &file)?;
    let results: Vec<ImpactResult> = b.evaluations.iter().map(|p| p.result.clone()).collect();
    let values: Vec<f64> = b.evaluations.iter().map(|p| p.value).collect();
    write_table(&dir.join("evaluations.csv"), None, Some((&settings.parameter, &values)), &results)?;
    match (b.value, b.bracket) {
        (Some(v), Some((lo, hi))) => eprintln!(
            "{}: {} = {v} ± {} (at {} m/s: {} at {lo}, {} at {hi}; {} runs, {:.0} s); results in {}",
            study.name,
            settings.parameter,
            0.5 * (hi - lo),
            settings.speed_m_per_s,
            b.evaluations.iter().find(|p| p.value == lo).map_or("", |p| p.result.outcome.name()),
            b.evaluations.iter().find(|p| p.value == hi).map_or("", |p| p.result.outcome.name()),
            b.evaluations.len(),
            file.wall_time_s,
            dir.display()
        ),
        _ => eprintln!("{}: no change of outcome in the range; results in {}", study.name, dir.display()),
    }
    for n in &b.notes {
        eprintln!("note: {n}");
    }
    Ok(())
}

/// The impact table (CSV, and Parquet when asked) of judged runs, with `lead` (a column's name
/// and one value per run) as its first column when given.
pub(super) fn write_table(
    csv: &Path,
    parquet: Option<&Path>,
    lead: Option<(&str, &[f64])>,
    results: &[ImpactResult],
) -> Result<(), output::OutputError> {
    let err = |path: &Path| {
        let path = path.to_path_buf();
        move |e: polars::prelude::PolarsError| output::OutputError::Table { path, message: e.to_string() }
    };
    let mut df = table::impacts(results).map_err(err(csv))?;
    if let Some((name, values)) = lead {
        df.insert_column(0, polars::prelude::Column::new(name.into(), values)).map_err(err(csv))?;
    }
    table::write_csv(&mut df, csv, 6).map_err(err(csv))?;
    if let Some(p) = parquet {
        table::write_parquet(&mut df, p).map_err(err(p))?;
    }
    Ok(())
}

/// Outcomes over evenly spaced speeds: sweep.csv and sweep.parquet.
pub fn sweep(
    args: &SceneArgs,
    (from, to, step): (f64, f64, f64),
    out: &OutArgs,
    parallel: Parallelism,
    executor: &ExecutorArgs,
    quiet: bool,
) -> Result<(), CliError> {
    if !(step > 0.0 && to >= from && from > 0.0) {
        return Err(input("--from, --to and --step must satisfy 0 < from <= to and step > 0"));
    }
    let study = args.study()?;
    let count = ((to - from) / step + 1e-9).floor() as usize + 1;
    let speeds: Vec<f64> = (0..count).map(|k| from + step * k as f64).collect();
    let tasks = speeds.iter().map(|&v| Task::at_speed(&study, v)).collect::<Result<Vec<_>, _>>()?;
    let executor = executor.executor(&study.name, parallel)?;
    let dir = out.prepare(&study.name, "sweep", &["sweep.csv", "sweep.parquet"])?;
    let start = Instant::now();
    let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new(count as u64) };
    bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed}").expect("valid template"));
    // Every finished speed is kept as it arrives, so that a sweep with a speed that stops still
    // writes the rows of the others (before it stops with that speed's diagnosis).
    let finished = std::sync::Mutex::new(Vec::new());
    let results = executor.impacts(&tasks, &|r| {
        report_impact(&bar, r);
        bar.inc(1);
        finished.lock().unwrap_or_else(|e| e.into_inner()).push(r.clone());
    });
    bar.finish_and_clear();
    let results = match results {
        Ok(results) => results,
        Err(e) => {
            let mut kept = finished.into_inner().unwrap_or_else(|e| e.into_inner());
            if !kept.is_empty() {
                kept.sort_by(|a, b| a.speed_m_per_s.total_cmp(&b.speed_m_per_s));
                write_table(&dir.join("sweep.csv"), Some(&dir.join("sweep.parquet")), None, &kept)?;
                eprintln!(
                    "{}: {} of {count} speeds finished; their rows are in {} (the others did not)",
                    study.name,
                    kept.len(),
                    dir.join("sweep.csv").display()
                );
            }
            return Err(e.into());
        }
    };
    write_table(&dir.join("sweep.csv"), Some(&dir.join("sweep.parquet")), None, &results)?;
    eprintln!(
        "{}: {} speeds in {:.0} s; results in {}",
        study.name,
        count,
        start.elapsed().as_secs_f64(),
        dir.display()
    );
    Ok(())
}

/// The shape at a profile's time against the profile: compare.json.
pub fn compare(args: &SceneArgs, profile_path: &Path, out: &OutArgs) -> Result<(), CliError> {
    let study = args.study()?;
    let profile = crate::study::profile::load(profile_path)?;
    let dir = out.prepare(&study.name, "compare", &["compare.json"])?;
    let d = study.plan.diameter_m(crate::study::observables::PARTICLE);
    let bar = spinner(false, "running to the profile time");
    let run = impact::run_past_contact(study.plan, profile.time_s, true);
    bar.finish_and_clear();
    let (sim, _) = run.map_err(|e| CliError::Stopped(e.to_string()))?;
    let c = crate::study::profile::compare(&sim, &profile, d);
    #[derive(Serialize)]
    struct CompareFile<'a> {
        profile: String,
        source: &'a str,
        obtained: crate::study::profile::Obtained,
        time_after_contact_s: f64,
        comparison: crate::study::profile::Comparison,
        version: String,
    }
    let file = CompareFile {
        profile: profile_path.display().to_string(),
        source: &profile.source,
        obtained: profile.obtained,
        time_after_contact_s: profile.time_s,
        comparison: c.clone(),
        version: output::version(),
    };
    output::write_json(&dir.join("compare.json"), &file)?;
    eprintln!(
        "mean boundary distance {:.3} D, max {:.3} D (boundary offset {:.3} D); width {:.3} vs {:.3} D; results in {}",
        c.mean_distance_over_d,
        c.max_distance_over_d,
        c.boundary_offset_over_d,
        c.width_simulated,
        c.width_reference,
        dir.display()
    );
    Ok(())
}

/// Each shortcut against a run without it: shortcuts.json, shortcuts.csv and README.md.
pub fn shortcuts(args: &SceneArgs, speeds: &[f64], window: Option<&Path>, out: &OutArgs) -> Result<(), CliError> {
    use crate::study::shortcuts;
    let study = args.study()?;
    if speeds.is_empty() || speeds.iter().any(|v| !(*v > 0.0 && *v <= 1e4)) {
        return Err(input("--speeds: every speed must lie in (0, 1e4] m/s"));
    }
    let bisection = match window {
        None => None,
        Some(f) => {
            let runs = std::fs::read_to_string(f)
                .map_err(|e| e.to_string())
                .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).map_err(|e| e.to_string()))
                .and_then(|v| v["runs"].as_u64().ok_or_else(|| "field `runs`: missing or not a count".to_string()))
                .map_err(|e| input(format!("{}: {e}", f.display())))?;
            Some(shortcuts::bisection_row(&study.window, runs as usize))
        }
    };
    let dir = out.prepare(&study.name, "shortcuts", &["shortcuts.json", "shortcuts.csv", "README.md"])?;
    let bar = spinner(false, "runs with and without each shortcut");
    let rows = shortcuts::measure(&study, speeds);
    bar.finish_and_clear();
    let rows = rows?;
    #[derive(Serialize)]
    struct File<'a> {
        scene: String,
        version: String,
        rows: &'a [shortcuts::Row],
        bisection: Option<shortcuts::BisectionRow>,
    }
    let file = File { scene: args.scene.display().to_string(), version: output::version(), rows: &rows, bisection };
    output::write_json(&dir.join("shortcuts.json"), &file)?;
    crate::report::write_shortcuts(&dir, &study, &rows, file.bisection.as_ref())?;
    for r in &rows {
        eprintln!(
            "{:>20} at {:6.1} m/s: steps {} vs {}, {:?}/{:?}, rebound change {:.2e} (tolerance {}){}",
            r.shortcut,
            r.speed_m_per_s,
            r.steps_with,
            r.steps_without,
            r.outcome_with,
            r.outcome_without,
            r.relative_change,
            r.tolerance.map_or("none: outcome only".to_string(), |t| t.to_string()),
            if r.within_tolerance { "" } else { "  OUTSIDE THE TOLERANCE" }
        );
    }
    Ok(())
}

/// One task of the Slurm executor (see `study::slurm::run_task`); exits 75 when it stopped on a
/// signal after writing its checkpoint.
pub fn task(file: &Path, threads: Option<usize>) -> Result<(), CliError> {
    let threads =
        threads.or_else(|| std::env::var("SLURM_CPUS_PER_TASK").ok().and_then(|v| v.parse().ok())).unwrap_or(1).max(1);
    match slurm::run_task(file, threads) {
        Ok(slurm::TaskEnd::Done) => Ok(()),
        Ok(slurm::TaskEnd::Stopped { .. }) => std::process::exit(slurm::REQUEUED),
        Err(message) if file.with_extension("error.txt").exists() => Err(CliError::Stopped(message)),
        Err(message) => Err(CliError::Input(message)),
    }
}
