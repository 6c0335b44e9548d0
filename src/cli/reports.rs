//! `report` (regenerate `reports/`: run the studies, then hand the results to `report`'s page
//! writers) and `calibrate` (one calibration with its report).

use super::{CliError, SceneArgs, spinner};
use crate::calibrate::{self, Problem};
use crate::output;
use crate::report::{self, calibration::CalibrationRun};
use crate::scene::Study;
use crate::study::{case_a, window};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A part of the reports, for `report --only`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Part {
    CaseA,
    Windows,
    Calibrations,
    Taylor,
}

/// Cells across the 42CrMo4 bar of the Taylor page's ladder.
const TAYLOR_LADDER: [u32; 4] = [16, 32, 48, 64];

/// The window studies of the Case B page.
const WINDOW_STUDIES: [&str; 3] = ["al-steel-window", "al-steel-window-strong-adhesion", "al-steel-window-calibrated"];

/// The calibration studies with a page of their own.
const CALIBRATIONS: [&str; 3] = ["calibrate-cu-jc", "calibrate-al-steel", "calibrate-al-steel-impulse-rz"];

/// Regenerate the reports into `out`: the parts in `only`, or all when it is empty.
pub fn report(out: &Path, data_dir: &Path, overrides: &[String], only: &[Part]) -> Result<(), CliError> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let study = |name: &str| Study::load(&root.join(format!("studies/{name}.toml")), overrides, data_dir);
    let wanted = |p: Part| only.is_empty() || only.contains(&p);
    let bar =
        spinner(false, "regenerating reports (Case A in both geometries, window searches, calibrations, Taylor bars)");
    let mut written: Vec<PathBuf> = Vec::new();
    let mut work = || -> Result<(), CliError> {
        if wanted(Part::CaseA) {
            let run = |name: &str| -> Result<case_a::CaseA, CliError> {
                case_a::run(study(name)?.plan, 25e-9).map_err(|e| CliError::Stopped(e.to_string()))
            };
            let (plane_strain, rz) = (run("cu-steel-700")?, run("cu-steel-700-rz")?);
            let dir = out.join("cu-steel-700");
            report::write_case_a(&dir, &plane_strain, Some(&rz))?;
            written.push(dir);
        }
        if wanted(Part::Windows) {
            let start = Instant::now();
            let mut searched = Vec::new();
            for name in WINDOW_STUDIES {
                let s = study(name)?;
                let t = Instant::now();
                let w = window::run(&s, &|_| {})?;
                searched.push((s, w, t.elapsed().as_secs_f64()));
            }
            written.extend(report::write_windows(out, data_dir, &searched, start.elapsed().as_secs_f64())?);
        }
        if wanted(Part::Taylor) {
            let bar = study("taylor-42crmo4-rz")?;
            let followed: Vec<_> = report::TAYLOR_OBSERVABLES
                .iter()
                .map(|n| crate::study::observables::named(n).expect("a registry observable"))
                .collect();
            let mut plans = Vec::new();
            for n in TAYLOR_LADDER {
                plans.push(bar.with(&[("resolution.particles_per_diameter", n as f64)])?.plan);
            }
            let plan_for = |n: u32| plans[TAYLOR_LADDER.iter().position(|&k| k == n).expect("a ladder level")].clone();
            let ladder = crate::study::converge::run(&TAYLOR_LADDER, bar.plan.time.end_time_s, &followed, &plan_for)
                .map_err(|e| CliError::Stopped(e.to_string()))?;
            let copper = study("taylor-cu-rz")?;
            let mut sim = crate::sph::Simulation::new(copper.plan);
            sim.run(|_| {}).map_err(|e| CliError::Stopped(e.to_string()))?;
            let reference = crate::study::reference::taylor_42crmo4(data_dir)?;
            let dir = out.join("taylor-rz");
            std::fs::create_dir_all(&dir).map_err(|e| CliError::Output(format!("{}: {e}", dir.display())))?;
            let page = report::taylor_page(
                &ladder,
                &reference,
                crate::study::observables::bar(&sim).as_ref(),
                &output::version(),
            );
            std::fs::write(dir.join("README.md"), page)
                .map_err(|e| CliError::Output(format!("{}: {e}", dir.display())))?;
            output::write_json(&dir.join("converge.json"), &ladder)?;
            written.push(dir);
        }
        if wanted(Part::Calibrations) {
            // Each calibration keeps its simulation cache in <out>/<name>/cache (out of git): a
            // rerun on the same machine replays it.
            for name in CALIBRATIONS {
                let dir = out.join(name);
                let path = root.join(format!("studies/{name}.toml"));
                let problem = Problem::from_study(study(name)?, &dir.join("cache")).map_err(calibration_error)?;
                calibration(&path, problem, &dir)?;
                written.push(dir);
            }
        }
        Ok(())
    };
    let result = work();
    bar.finish_and_clear();
    for w in &written {
        eprintln!("wrote {}", w.display());
    }
    result
}

/// A calibration's error, by exit code: a bad study is input, the rest a stopped run.
fn calibration_error(e: calibrate::CalibrationError) -> CliError {
    match e {
        calibrate::CalibrationError::Scene(e) => e.into(),
        calibrate::CalibrationError::Invalid(m) => CliError::Input(m),
        calibrate::CalibrationError::Io(m) => CliError::Output(m),
        e @ calibrate::CalibrationError::Simulation(_) => CliError::Stopped(e.to_string()),
        calibrate::CalibrationError::Study(e) => e.into(),
    }
}

/// Run `problem` (built from the study at `path`) and write its report into `dir`.
fn calibration(path: &Path, problem: Problem, dir: &Path) -> Result<CalibrationRun, CliError> {
    let start = Instant::now();
    let (name, description) = (problem.study.name.clone(), problem.study.description.clone());
    let particles_per_diameter = problem.study.particles_per_diameter();
    let result = calibrate::run(problem).map_err(calibration_error)?;
    let run = CalibrationRun {
        // Relative to the crate root when inside it, so that committed reports name no machine.
        study: path.strip_prefix(env!("CARGO_MANIFEST_DIR")).unwrap_or(path).display().to_string(),
        name,
        description,
        particles_per_diameter,
        wall_time_s: start.elapsed().as_secs_f64(),
        version: output::version(),
        result,
    };
    report::calibration::write(dir, &run)?;
    Ok(run)
}

/// One calibration: calibration.json, iterations.csv, the page and figures in the output folder.
pub fn calibrate(
    args: &SceneArgs,
    out: Option<PathBuf>,
    resume: bool,
    executor: &super::ExecutorArgs,
) -> Result<(), CliError> {
    let study = args.study()?;
    let out = out.unwrap_or_else(|| Path::new("runs").join(format!("{}-calibration", study.name)));
    let executor = executor.executor(&study.name, super::Parallelism::Across)?;
    let mut problem = Problem::from_study(study, &out.join("cache")).map_err(calibration_error)?;
    problem.executor = executor;
    if !resume {
        output::prepare_dir(&out, false, &[], &[])
            .map_err(|e| CliError::Output(format!("{e} (or pass --resume to continue the run there)")))?;
    }
    let bar = spinner(false, "calibrating");
    let result = calibration(&args.scene, problem, &out);
    bar.finish_and_clear();
    let run = result?;
    let fit = &run.result;
    for (p, v) in fit.parameters.iter().zip(&fit.best) {
        eprintln!("{} = {v:.6e}", p.path);
    }
    eprintln!(
        "cost {:.3e} after {} iterations ({} runs, {} cached, {:.0} s); results in {}",
        fit.cost,
        fit.iterations,
        fit.stats.runs,
        fit.stats.cache_hits,
        run.wall_time_s,
        out.display()
    );
    for w in &fit.warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}
