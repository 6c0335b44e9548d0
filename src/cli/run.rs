//! `run` (one simulation with its outputs), `plan` (what a scene would run) and `params` (the
//! parameter table).

use super::{CliError, OutArgs, SceneArgs};
use crate::output::{self, RunWriter};
use crate::scene::params;
use crate::sph::{Simulation, diagnostics};
use indicatif::{ProgressBar, ProgressStyle};
use std::time::Instant;

/// Run one simulation; summary.json, history.csv and snapshots in the output folder.
pub fn run(args: &SceneArgs, out: &OutArgs, threads: Option<usize>, quiet: bool) -> Result<(), CliError> {
    let study = args.study()?;
    let dir = out.out.clone().unwrap_or_else(|| std::path::Path::new("runs").join(&study.name));
    let plan = study.plan;
    let mut writer = RunWriter::create(&dir, &plan, out.force)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::Output(format!("cannot start worker threads: {e}")))?;
    pool.install(|| {
        let start = Instant::now();
        let end = plan.time.end_time_s;
        let mut sim = Simulation::new(plan);
        let initial = diagnostics::energy(&sim);
        let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new((end * 1e12).round() as u64) };
        bar.set_style(
            ProgressStyle::with_template("{bar:40.cyan/blue} {msg}").expect("valid template").progress_chars("=> "),
        );
        let mut write_error = writer.observe(&sim).err();
        let result = sim.run(|s| {
            if write_error.is_none() {
                write_error = writer.observe(s).err();
            }
            bar.set_position((s.time_s * 1e12) as u64);
            if s.step % 20 == 0 {
                let secs = start.elapsed().as_secs_f64().max(1e-9);
                bar.set_message(format!(
                    "t = {:.1}/{:.1} ns, step {}, {:.0} steps/s",
                    s.time_s * 1e9,
                    end * 1e9,
                    s.step,
                    s.step as f64 / secs
                ));
            }
        });
        bar.finish_and_clear();
        let error = result.as_ref().err().map(|e| e.to_string());
        let summary = output::summary(&sim, &initial, start.elapsed().as_secs_f64(), error.clone());
        writer.finish(&summary)?;
        if let Some(e) = write_error {
            return Err(e.into());
        }
        if let Some(e) = error {
            return Err(CliError::Stopped(format!("{e}\n(partial results in {})", dir.display())));
        }
        eprintln!(
            "{}: {} particles, {} steps to {:.1} ns in {:.1} s; energy error {:.2e} of initial kinetic; results in {}",
            summary.name,
            summary.particles,
            summary.steps,
            summary.end_time_s * 1e9,
            summary.wall_time_s,
            summary.energy_error_over_initial_kinetic,
            dir.display()
        );
        Ok(())
    })
}

/// Print the resolved plan as JSON (stdout) and the passes it runs (stderr).
pub fn plan(args: &SceneArgs) -> Result<(), CliError> {
    let study = args.study()?;
    println!("{}", serde_json::to_string_pretty(&study.plan).expect("plan serialises"));
    eprintln!("passes, in order: {}", study.plan.passes().join(" → "));
    Ok(())
}

/// Print the parameter table.
pub fn params() {
    println!("{:<44} {:<20} {:>10} {:>10}  description", "path", "unit", "min", "max");
    for p in params::PARAMS {
        println!("{:<44} {:<20} {:>10.3e} {:>10.3e}  {}", p.path, p.unit, p.min, p.max, p.description);
    }
    for p in params::MATERIAL_PARAMS {
        let path = format!("materials.<name>.{}", p.key);
        println!("{:<44} {:<20} {:>10.3e} {:>10.3e}  {}", path, p.unit, p.min, p.max, p.description);
    }
}
