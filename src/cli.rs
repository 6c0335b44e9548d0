//! The command-line tool. Thin: parse arguments, run a command, map errors to exit codes
//! (0 success, 1 output or I/O error, 2 bad input, 3 simulation stopped early).

use crate::output::{self, RunWriter};
use crate::scene::{self, materials, params};
use crate::sph::{Simulation, diagnostics};
use crate::study::impact::{self, ImpactResult};
use crate::study::{table, window as window_search};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(name = "coldspray", version, about = "2D SPH simulation of cold-spray particle impact", long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Scene options shared by commands that read a scene.
#[derive(clap::Args, Debug, Clone)]
pub struct SceneArgs {
    /// Scene file (TOML), e.g. studies/cu-steel-700.toml.
    pub scene: PathBuf,
    /// Override a scene value by its path, e.g. --set particle.velocity_m_per_s=600 (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Folder with materials/ (default: $COLDSPRAY_DATA or the crate's reference-data/).
    #[arg(long, value_name = "DIR")]
    pub data_dir: Option<PathBuf>,
}

/// Where a command writes (shared by every command that writes a folder).
#[derive(clap::Args, Debug, Clone)]
pub struct OutArgs {
    /// Output folder (default: runs/<scene name>[-<command>]/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Overwrite the files this command writes in a non-empty output folder (and only those).
    #[arg(long)]
    pub force: bool,
}

impl SceneArgs {
    fn data_dir(&self) -> PathBuf {
        self.data_dir.clone().unwrap_or_else(materials::default_data_dir)
    }
}

/// What `bench` times.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Steps timed at each thread count.
    #[arg(long, default_value_t = 50)]
    steps: u64,
    /// Thread counts to time.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    threads: Vec<usize>,
    /// Time after first contact at which timing starts (s).
    #[arg(long, default_value_t = 20e-9)]
    after_contact_s: f64,
    /// Also time the scene at these resolutions (cells across the particle) for the scaling
    /// table: time per step against particle count; e.g. 10,14,20,28.
    #[arg(long, value_delimiter = ',')]
    resolutions: Vec<u32>,
}

/// Where a multi-run command spends its threads (one level of parallelism at a time).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parallelism {
    /// Several runs at once, each on one thread.
    Across,
    /// One run at a time, each on all threads.
    Inside,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run one simulation; writes summary.json, history.csv and VTK snapshots to --out.
    Run {
        #[command(flatten)]
        scene: SceneArgs,
        #[command(flatten)]
        output: OutArgs,
        /// Worker threads (default: all cores). Results are identical at any count.
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Find the deposition window (v_cr, v_max) by bracketing and bisection over impact speed;
    /// writes window.json and evaluations.csv to --out.
    Window {
        #[command(flatten)]
        scene: SceneArgs,
        #[command(flatten)]
        output: OutArgs,
        /// No progress display.
        #[arg(long)]
        quiet: bool,
    },
    /// Run a list of impact speeds and tabulate the outcomes (CSV and Parquet in --out).
    Sweep {
        #[command(flatten)]
        scene: SceneArgs,
        /// Lowest speed (m/s).
        #[arg(long)]
        from: f64,
        /// Highest speed (m/s), included when on the step grid.
        #[arg(long)]
        to: f64,
        /// Speed step (m/s).
        #[arg(long)]
        step: f64,
        #[command(flatten)]
        output: OutArgs,
        /// Parallelism: across speeds (one thread per run) or inside each run.
        #[arg(long, value_enum, default_value_t = Parallelism::Across)]
        parallel: Parallelism,
        /// No progress display.
        #[arg(long)]
        quiet: bool,
    },
    /// Check the Dykhuizen et al. (1999) trends over impact speed and particle size; writes
    /// trends.json and trends.csv to --out.
    Trends {
        #[command(flatten)]
        scene: SceneArgs,
        /// Impact speeds (m/s).
        #[arg(long, value_delimiter = ',', default_value = "600,700,800")]
        speeds: Vec<f64>,
        /// Particle diameters (m).
        #[arg(long, value_delimiter = ',', default_value = "12.5e-6,25e-6")]
        diameters: Vec<f64>,
        /// Time after first contact at which shapes are taken (s).
        #[arg(long, default_value_t = 100e-9)]
        after_contact_s: f64,
        #[command(flatten)]
        output: OutArgs,
    },
    /// Run a scene to a profile's time after first contact and compare the shape with the profile
    /// (mean and maximum boundary distance, widths and heights); writes compare.json to --out.
    Compare {
        #[command(flatten)]
        scene: SceneArgs,
        /// Profile file in the format of reference-data/profiles/README.md.
        #[arg(long, value_name = "FILE")]
        profile: PathBuf,
        #[command(flatten)]
        output: OutArgs,
    },
    /// Regenerate the validation reports into --out: the Case A page, the Case B window page
    /// (three window studies) and the calibration pages (cached simulations are replayed).
    Report {
        /// Only these parts (comma-separated): case-a, windows, calibrations (default: all).
        #[arg(long, value_delimiter = ',', value_enum)]
        only: Vec<crate::report::Part>,
        /// Output folder.
        #[arg(long, value_name = "DIR", default_value = "reports")]
        out: PathBuf,
        /// Override a value of every study, e.g. --set resolution.particles_per_diameter=10.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// Folder with materials/ (default: $COLDSPRAY_DATA or the crate's reference-data/).
        #[arg(long, value_name = "DIR")]
        data_dir: Option<PathBuf>,
    },
    /// Time steps of a scene in contact: particles, pairs per step, particle-steps/s and pair
    /// visits/s at each thread count, measured in one run; with --resolutions also the scaling
    /// table (time per step against particle count). Writes bench.json (and scaling.csv,
    /// scaling.png/svg) to --out.
    Bench {
        #[command(flatten)]
        bench: BenchArgs,
        #[command(flatten)]
        output: OutArgs,
    },
    /// Run time against error: the impact at a ladder of resolutions, observed order of
    /// convergence and Richardson estimates; writes converge.json to --out.
    Converge {
        #[command(flatten)]
        scene: SceneArgs,
        /// Cells across the particle, coarsest first.
        #[arg(long, value_delimiter = ',', default_value = "10,14,20,28")]
        resolutions: Vec<u32>,
        /// Time after first contact at which shapes are taken (s).
        #[arg(long, default_value_t = 100e-9)]
        after_contact_s: f64,
        /// Converge the deposition window instead: the study's window search (its [window]
        /// section) at each resolution; writes window_converge.json and README.md.
        #[arg(long)]
        window: bool,
        #[command(flatten)]
        output: OutArgs,
    },
    /// Fit the scene values listed in the study's [calibration] section to its targets
    /// (Nelder–Mead, argmin); every evaluation is cached in --out/cache, so --resume continues an
    /// interrupted run with nothing lost. Writes calibration.json and iterations.csv.
    Calibrate {
        #[command(flatten)]
        scene: SceneArgs,
        /// Output folder (default: runs/<scene name>-calibration/).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Continue in a folder that holds an earlier run (its cache is reused).
        #[arg(long)]
        resume: bool,
    },
    /// What each shortcut saves and changes: free flight coasted, early stop, heat conduction
    /// dropped, each against a run without it at each speed, plus bisection against a sweep.
    /// Writes shortcuts.json, shortcuts.csv and README.md (the table) to --out.
    Shortcuts {
        #[command(flatten)]
        scene: SceneArgs,
        /// Impact speeds (m/s).
        #[arg(long, value_delimiter = ',', default_value = "450,900")]
        speeds: Vec<f64>,
        /// A window.json of this scene's window search (its run count gives the bisection row).
        #[arg(long, value_name = "FILE")]
        window: Option<PathBuf>,
        #[command(flatten)]
        output: OutArgs,
    },
    /// Stability under stress: a grid over speed, Courant number, resolution and end time; each
    /// cell ends finite with its energy budget closing, or stops with a diagnosis. Writes
    /// stress.json and stress.csv to --out.
    Stress {
        #[command(flatten)]
        scene: SceneArgs,
        #[arg(long, value_delimiter = ',', default_value = "100,700,1500")]
        speeds: Vec<f64>,
        #[arg(long, value_delimiter = ',', default_value = "0.1,0.3,0.9,3")]
        courants: Vec<f64>,
        #[arg(long, value_delimiter = ',', default_value = "8,12")]
        resolutions: Vec<u32>,
        /// End times (s).
        #[arg(long, value_delimiter = ',', default_value = "100e-9,400e-9")]
        end_times: Vec<f64>,
        /// Step budget of every cell (a cell that needs more stops cleanly).
        #[arg(long, default_value_t = 100_000)]
        max_steps: u64,
        #[command(flatten)]
        output: OutArgs,
    },
    /// Print the resolved plan of a scene (what would run) as JSON, without running it.
    Plan {
        #[command(flatten)]
        scene: SceneArgs,
    },
    /// List every numeric scene parameter with its unit, allowed range and meaning.
    Params,
}

/// Entry point; returns the process exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    match cli.command {
        Command::Run { scene, output: OutArgs { out, force }, threads, quiet } => {
            run(&scene, out, force, threads, quiet)
        }
        Command::Window { scene, output: OutArgs { out, force }, quiet } => window(&scene, out, force, quiet),
        Command::Sweep { scene, from, to, step, output: OutArgs { out, force }, parallel, quiet } => {
            sweep(&scene, (from, to, step), out, force, parallel, quiet)
        }
        Command::Trends { scene, speeds, diameters, after_contact_s, output: OutArgs { out, force } } => {
            trends(&scene, &speeds, &diameters, after_contact_s, out, force)
        }
        Command::Compare { scene, profile, output: OutArgs { out, force } } => compare(&scene, &profile, out, force),
        Command::Report { only, out, set, data_dir } => {
            let dir = data_dir.unwrap_or_else(materials::default_data_dir);
            let bar = spinner(false, "regenerating reports (Case A run, window searches, calibrations)");
            let result = crate::report::generate(&out, &dir, &set, &only);
            bar.finish_and_clear();
            match result {
                Ok(written) => {
                    for w in written {
                        eprintln!("wrote {}", w.display());
                    }
                    0
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    1
                }
            }
        }
        Command::Bench { bench: b, output: OutArgs { out, force } } => bench(&b, out, force),
        Command::Converge { scene, resolutions, window: true, output: OutArgs { out, force }, .. } => {
            converge_window(&scene, &resolutions, out, force)
        }
        Command::Converge { scene, resolutions, after_contact_s, window: false, output: OutArgs { out, force } } => {
            converge(&scene, &resolutions, after_contact_s, out, force)
        }
        Command::Calibrate { scene, out, resume } => calibrate_cmd(&scene, out, resume),
        Command::Shortcuts { scene, speeds, window, output: OutArgs { out, force } } => {
            shortcuts(&scene, &speeds, window.as_deref(), out, force)
        }
        Command::Stress {
            scene,
            speeds,
            courants,
            resolutions,
            end_times,
            max_steps,
            output: OutArgs { out, force },
        } => {
            let grid = crate::study::stress::Grid {
                speeds_m_per_s: speeds,
                courants,
                resolutions,
                end_times_s: end_times,
                max_steps,
            };
            stress(&scene, &grid, out, force)
        }
        Command::Plan { scene } => match scene::load_plan(&scene.scene, &scene.set, &scene.data_dir()) {
            Ok((_, plan)) => {
                println!("{}", serde_json::to_string_pretty(&plan).expect("plan serialises"));
                0
            }
            Err(e) => {
                eprintln!("error: {e}");
                2
            }
        },
        Command::Params => {
            println!("{:<44} {:<20} {:>10} {:>10}  description", "path", "unit", "min", "max");
            for p in params::PARAMS {
                println!("{:<44} {:<20} {:>10.3e} {:>10.3e}  {}", p.path, p.unit, p.min, p.max, p.description);
            }
            for p in params::MATERIAL_PARAMS {
                let path = format!("materials.<name>.{}", p.key);
                println!("{:<44} {:<20} {:>10.3e} {:>10.3e}  {}", path, p.unit, p.min, p.max, p.description);
            }
            0
        }
    }
}

fn run(args: &SceneArgs, out: Option<PathBuf>, force: bool, threads: Option<usize>, quiet: bool) -> i32 {
    let (scene, plan) = match scene::load_plan(&args.scene, &args.set, &args.data_dir()) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    let out = out.unwrap_or_else(|| Path::new("runs").join(&scene.name));
    let mut writer = match RunWriter::create(&out, &plan, force) {
        Ok(w) => w,
        Err(e) => {
            eprintln!("error: {e}");
            return 1;
        }
    };
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot start worker threads: {e}");
            return 1;
        }
    };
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
        if let Err(e) = writer.finish(&summary) {
            eprintln!("error: {e}");
            return 1;
        }
        if let Some(e) = write_error {
            eprintln!("error: {e}");
            return 1;
        }
        match error {
            Some(e) => {
                eprintln!("error: {e}\n(partial results in {})", out.display());
                3
            }
            None => {
                eprintln!(
                    "{}: {} particles, {} steps to {:.1} ns in {:.1} s; energy error {:.2e} of initial kinetic; results in {}",
                    summary.name,
                    summary.particles,
                    summary.steps,
                    summary.end_time_s * 1e9,
                    summary.wall_time_s,
                    summary.energy_error_over_initial_kinetic,
                    out.display()
                );
                0
            }
        }
    })
}

/// Judge one impact of `scene` at `speed`.
fn judge(args: &SceneArgs, scene: &scene::Scene, speed: f64, threads: usize) -> Result<ImpactResult, String> {
    impact::judge_scene(scene, &args.scene, &args.data_dir(), speed, threads)
}

fn spinner(quiet: bool, what: &str) -> ProgressBar {
    let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new_spinner() };
    bar.set_style(ProgressStyle::with_template("{spinner} {elapsed} {msg}").expect("valid template"));
    bar.set_message(what.to_string());
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// A line above the progress bar (or on stderr when the bar is hidden, e.g. not a terminal).
fn say(bar: &ProgressBar, line: String) {
    if bar.is_hidden() { eprintln!("{line}") } else { bar.println(line) }
}

fn report(bar: &ProgressBar, r: &ImpactResult) {
    let line = format!(
        "  {:7.1} m/s: {:?}, rebound distance {:.3e} m{}, {} steps, {:.1} s",
        r.speed_m_per_s,
        r.outcome,
        r.rebound_distance_m,
        if r.stopped_early { " (stopped early)" } else { "" },
        r.steps,
        r.wall_time_s
    );
    // A hidden bar (no terminal) prints nothing, so the line goes to stderr directly.
    say(bar, line);
}

fn window(args: &SceneArgs, out: Option<PathBuf>, force: bool, quiet: bool) -> i32 {
    let scene = match load_scene(args) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let out = out.unwrap_or_else(|| Path::new("runs").join(format!("{}-window", scene.name)));
    if let Err(e) = output::prepare_dir(&out, force, &["window.json", "evaluations.csv"], &[]) {
        eprintln!("error: {e}");
        return 1;
    }
    let start = Instant::now();
    let settings = window_search::Settings {
        from_m_per_s: scene.window.from_m_per_s,
        to_m_per_s: scene.window.to_m_per_s,
        scan_points: scene.window.scan_points as usize,
        tolerance_m_per_s: scene.window.tolerance_m_per_s,
    };
    let bar = spinner(quiet, "searching the deposition window");
    let eval = |v: f64| {
        let r = judge(args, &scene, v, 1);
        if let Ok(r) = &r {
            report(&bar, r);
        }
        r
    };
    let result = window_search::search(&settings, &eval);
    bar.finish_and_clear();
    let w = match result {
        Ok(w) => w,
        Err(e) => {
            eprintln!("error: {e}");
            return 3;
        }
    };
    // The same window.json as `report` writes.
    let file = crate::report::window_file(&scene.name, &scene, &w, start.elapsed().as_secs_f64());
    if let Err(e) = write_window(&out, &file, &w.evaluations) {
        eprintln!("error: {e}");
        return 1;
    }
    let show =
        |v: Option<f64>| v.map_or("none in range".to_string(), |v| format!("{v:.1} ± {:.1} m/s", w.tolerance_m_per_s));
    eprintln!(
        "{}: v_cr = {}, v_max = {} ({} runs, {:.0} s); results in {}",
        scene.name,
        show(w.v_cr_m_per_s),
        show(w.v_max_m_per_s),
        w.evaluations.len(),
        file.wall_time_s,
        out.display()
    );
    for n in &w.notes {
        eprintln!("note: {n}");
    }
    0
}

fn write_window(
    out: &Path,
    file: &crate::report::WindowFile,
    evaluations: &[ImpactResult],
) -> Result<(), output::OutputError> {
    output::write_json(&out.join("window.json"), file)?;
    write_table(&out.join("evaluations.csv"), None, evaluations)
}

fn write_table(csv: &Path, parquet: Option<&Path>, results: &[ImpactResult]) -> Result<(), output::OutputError> {
    let err = |path: &Path| {
        let path = path.to_path_buf();
        move |e: polars::prelude::PolarsError| output::OutputError::Table { path, message: e.to_string() }
    };
    let mut df = table::impacts(results).map_err(err(csv))?;
    table::write_csv(&mut df, csv, 6).map_err(err(csv))?;
    if let Some(p) = parquet {
        table::write_parquet(&mut df, p).map_err(err(p))?;
    }
    Ok(())
}

fn sweep(
    args: &SceneArgs,
    (from, to, step): (f64, f64, f64),
    out: Option<PathBuf>,
    force: bool,
    parallel: Parallelism,
    quiet: bool,
) -> i32 {
    if !(step > 0.0 && to >= from && from > 0.0) {
        eprintln!("error: --from, --to and --step must satisfy 0 < from <= to and step > 0");
        return 2;
    }
    let scene = match load_scene(args) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let count = ((to - from) / step + 1e-9).floor() as usize + 1;
    let speeds: Vec<f64> = (0..count).map(|k| from + step * k as f64).collect();
    let out = out.unwrap_or_else(|| Path::new("runs").join(format!("{}-sweep", scene.name)));
    if let Err(e) = output::prepare_dir(&out, force, &["sweep.csv", "sweep.parquet"], &[]) {
        eprintln!("error: {e}");
        return 1;
    }
    let start = Instant::now();
    let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new(count as u64) };
    bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed}").expect("valid template"));
    let one = |v: f64, threads: usize| {
        let r = judge(args, &scene, v, threads);
        if let Ok(r) = &r {
            report(&bar, r);
        }
        bar.inc(1);
        r
    };
    let results: Result<Vec<ImpactResult>, String> = match parallel {
        Parallelism::Across => speeds.par_iter().map(|&v| one(v, 1)).collect(),
        Parallelism::Inside => speeds.iter().map(|&v| one(v, rayon::current_num_threads())).collect(),
    };
    bar.finish_and_clear();
    let results = match results {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 3;
        }
    };
    if let Err(e) = write_table(&out.join("sweep.csv"), Some(&out.join("sweep.parquet")), &results) {
        eprintln!("error: {e}");
        return 1;
    }
    eprintln!(
        "{}: {} speeds in {:.0} s; results in {}",
        scene.name,
        count,
        start.elapsed().as_secs_f64(),
        out.display()
    );
    0
}

fn load_scene(args: &SceneArgs) -> Result<scene::Scene, i32> {
    scene::load(&args.scene, &args.set)
        .and_then(|s| {
            scene::resolve(&s, &args.scene, &args.data_dir())?;
            Ok(s)
        })
        .map_err(|e| {
            eprintln!("error: {e}");
            2
        })
}

fn trends(args: &SceneArgs, speeds: &[f64], diameters: &[f64], after: f64, out: Option<PathBuf>, force: bool) -> i32 {
    let scene = match load_scene(args) {
        Ok(s) => s,
        Err(code) => return code,
    };
    if speeds.len() < 2 || diameters.is_empty() || speeds.iter().chain(diameters).any(|v| !(*v > 0.0)) || !(after > 0.0)
    {
        eprintln!(
            "error: --speeds needs two or more positive speeds, --diameters one or more positive diameters, --after-contact-s > 0"
        );
        return 2;
    }
    let out = out.unwrap_or_else(|| Path::new("runs").join(format!("{}-trends", scene.name)));
    if let Err(e) = output::prepare_dir(&out, force, &["trends.json", "trends.csv"], &[]) {
        eprintln!("error: {e}");
        return 1;
    }
    let plan_for = |v: f64, d: f64| {
        let mut s = scene.clone();
        s.particle.velocity_m_per_s = v;
        s.particle.diameter_m = d;
        scene::resolve(&s, &args.scene, &args.data_dir()).expect("checked above; speed and diameter in range")
    };
    for &v in speeds {
        for &d in diameters {
            let mut s = scene.clone();
            s.particle.velocity_m_per_s = v;
            s.particle.diameter_m = d;
            if let Err(e) = scene::resolve(&s, &args.scene, &args.data_dir()) {
                eprintln!("error: {e}");
                return 2;
            }
        }
    }
    let bar = spinner(false, &format!("{} cases", speeds.len() * diameters.len()));
    let result = crate::study::trends::run(speeds, diameters, after, &plan_for);
    bar.finish_and_clear();
    let t = match result {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e}");
            return 3;
        }
    };
    let csv = out.join("trends.csv");
    let df = table::trends(&t.cases);
    let written = df
        .map_err(|e| output::OutputError::Table { path: csv.clone(), message: e.to_string() })
        .and_then(|mut df| {
            table::write_csv(&mut df, &csv, 6)
                .map_err(|e| output::OutputError::Table { path: csv.clone(), message: e.to_string() })
        })
        .and_then(|_| output::write_json(&out.join("trends.json"), &t));
    if let Err(e) = written {
        eprintln!("error: {e}");
        return 1;
    }
    for c in &t.checks {
        eprintln!("{}: {} ({})", c.id, if c.held { "held" } else { "NOT held" }, c.detail);
    }
    eprintln!("results in {}", out.display());
    0
}

fn compare(args: &SceneArgs, profile_path: &Path, out: Option<PathBuf>, force: bool) -> i32 {
    let scene = match load_scene(args) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let profile = match crate::study::profile::load(profile_path) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    let out = out.unwrap_or_else(|| Path::new("runs").join(format!("{}-compare", scene.name)));
    if let Err(e) = output::prepare_dir(&out, force, &["compare.json"], &[]) {
        eprintln!("error: {e}");
        return 1;
    }
    let plan = scene::resolve(&scene, &args.scene, &args.data_dir()).expect("resolved above");
    let bar = spinner(false, "running to the profile time");
    let run = impact::run_past_contact(plan, profile.time_s, true);
    bar.finish_and_clear();
    let (sim, _) = match run {
        Ok(x) => x,
        Err(e) => {
            eprintln!("error: {e}");
            return 3;
        }
    };
    let c = crate::study::profile::compare(&sim, &profile, scene.particle.diameter_m);
    #[derive(Serialize)]
    struct CompareFile<'a> {
        profile: String,
        source: &'a str,
        obtained: &'a str,
        time_after_contact_s: f64,
        comparison: crate::study::profile::Comparison,
        version: String,
    }
    let file = CompareFile {
        profile: profile_path.display().to_string(),
        source: &profile.source,
        obtained: &profile.obtained,
        time_after_contact_s: profile.time_s,
        comparison: c.clone(),
        version: output::version(),
    };
    if let Err(e) = output::write_json(&out.join("compare.json"), &file) {
        eprintln!("error: {e}");
        return 1;
    }
    eprintln!(
        "mean boundary distance {:.3} D, max {:.3} D (boundary offset {:.3} D); width {:.3} vs {:.3} D; results in {}",
        c.mean_distance_over_d,
        c.max_distance_over_d,
        c.boundary_offset_over_d,
        c.width_simulated,
        c.width_reference,
        out.display()
    );
    0
}

fn bench(args: &BenchArgs, out: Option<PathBuf>, force: bool) -> i32 {
    use crate::study::bench;
    let (scene, plan) = match scene::load_plan(&args.scene.scene, &args.scene.set, &args.scene.data_dir()) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    if args.steps == 0 || args.threads.is_empty() || args.threads.contains(&0) || args.resolutions.contains(&0) {
        eprintln!("error: --steps must be ≥ 1, every --threads entry ≥ 1 and every --resolutions entry ≥ 1");
        return 2;
    }
    let out = out.unwrap_or_else(|| Path::new("runs").join(format!("{}-bench", scene.name)));
    let files = ["bench.json", "scaling.csv", "scaling.png", "scaling.svg"];
    if let Err(e) = output::prepare_dir(&out, force, &files, &[]) {
        eprintln!("error: {e}");
        return 1;
    }
    let bar = spinner(false, "timing the scene");
    let main = match bench::bench_plan(plan, args.after_contact_s, args.steps, &args.threads) {
        Ok(b) => b,
        Err(e) => {
            bar.finish_and_clear();
            eprintln!("error: {e}");
            return 3;
        }
    };
    for t in &main.timings {
        say(
            &bar,
            format!(
                "{} thread(s): {} particles, {} list pairs, {:.0} pair visits per step, {:.3e} particle-steps/s, {:.3e} pair visits/s",
                t.threads,
                main.particles,
                main.list_pairs,
                main.pair_visits_per_step,
                t.particle_steps_per_s,
                t.pair_visits_per_s
            ),
        );
    }
    let mut scaling = Vec::new();
    for &n in &args.resolutions {
        bar.set_message(format!("scaling: {n} cells across"));
        let mut s = scene.clone();
        s.resolution.particles_per_diameter = n;
        let row = scene::resolve(&s, &args.scene.scene, &args.scene.data_dir())
            .map_err(|e| e.to_string())
            .and_then(|plan| bench::bench_plan(plan, args.after_contact_s, args.steps, &args.threads));
        match row {
            Ok(b) => {
                say(
                    &bar,
                    format!(
                        "  {n} cells: {} particles, {}",
                        b.particles,
                        b.timings
                            .iter()
                            .map(|t| format!("{:.3e} s/step on {}", t.seconds_per_step, t.threads))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                );
                scaling.push(bench::ScalingRow { particles_per_diameter: n, bench: b });
            }
            Err(e) => {
                bar.finish_and_clear();
                eprintln!("error: at {n} cells: {e}");
                return 3;
            }
        }
    }
    bar.finish_and_clear();
    let exponents: Vec<(usize, Option<f64>)> = args
        .threads
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            let pts: Vec<(f64, f64)> =
                scaling.iter().map(|r| (r.bench.particles as f64, r.bench.timings[k].seconds_per_step)).collect();
            (t, bench::log_log_slope(&pts))
        })
        .collect();
    #[derive(Serialize)]
    struct BenchFile<'a> {
        scene: String,
        version: String,
        after_contact_s: f64,
        bench: &'a bench::Bench,
        speedup_over_first: Vec<f64>,
        scaling: &'a [bench::ScalingRow],
        /// (threads, least-squares exponent of s/step against particles).
        scaling_exponents: &'a [(usize, Option<f64>)],
    }
    let file = BenchFile {
        scene: args.scene.scene.display().to_string(),
        version: output::version(),
        after_contact_s: args.after_contact_s,
        speedup_over_first: main.timings.iter().map(|r| main.timings[0].seconds / r.seconds).collect(),
        bench: &main,
        scaling: &scaling,
        scaling_exponents: &exponents,
    };
    if let Err(e) = output::write_json(&out.join("bench.json"), &file) {
        eprintln!("error: {e}");
        return 1;
    }
    if !scaling.is_empty()
        && let Err(e) = crate::report::write_scaling(&out, &scaling, &args.threads)
    {
        eprintln!("error: {e}");
        return 1;
    }
    for (t, e) in &exponents {
        if let Some(e) = e {
            eprintln!("time per step ∝ particles^{e:.3} on {t} thread(s)");
        }
    }
    0
}

fn converge(args: &SceneArgs, resolutions: &[u32], after: f64, out: Option<PathBuf>, force: bool) -> i32 {
    let scene = match load_scene(args) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let mut plans = Vec::new();
    for &n in resolutions {
        let mut s = scene.clone();
        s.resolution.particles_per_diameter = n;
        match scene::resolve(&s, &args.scene, &args.data_dir()) {
            Ok(p) => plans.push((n, p)),
            Err(e) => {
                eprintln!("error: {e}");
                return 2;
            }
        }
    }
    if resolutions.windows(2).any(|w| w[1] <= w[0]) || !(after > 0.0) {
        eprintln!("error: --resolutions must increase and --after-contact-s be > 0");
        return 2;
    }
    let out = out.unwrap_or_else(|| Path::new("runs").join(format!("{}-converge", scene.name)));
    if let Err(e) =
        output::prepare_dir(&out, force, &["converge.json", "README.md", "converge.png", "converge.svg"], &[])
    {
        eprintln!("error: {e}");
        return 1;
    }
    let plan_for = |n: u32| plans.iter().find(|(m, _)| *m == n).expect("resolved above").1.clone();
    let bar = spinner(false, &format!("{} resolutions", resolutions.len()));
    let result = crate::study::converge::run(resolutions, after, &plan_for);
    bar.finish_and_clear();
    let c = match result {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return 3;
        }
    };
    for l in &c.levels {
        eprintln!(
            "{:>4} cells: {:>7} particles, {:>6} steps, {:>7.1} s, {:?}",
            l.particles_per_diameter, l.particles, l.steps, l.wall_time_s, l.values
        );
    }
    for e in &c.estimates {
        eprintln!("{}: order {:?}, Richardson {:?} {}", e.observable, e.observed_order, e.richardson, e.note);
    }
    let written = output::write_json(&out.join("converge.json"), &c)
        .map_err(|e| e.to_string())
        .and_then(|_| crate::report::write_converge(&out, &scene.name, &c).map_err(|e| e.to_string()));
    if let Err(e) = written {
        eprintln!("error: {e}");
        return 1;
    }
    0
}

fn converge_window(args: &SceneArgs, resolutions: &[u32], out: Option<PathBuf>, force: bool) -> i32 {
    let scene = match load_scene(args) {
        Ok(s) => s,
        Err(code) => return code,
    };
    if resolutions.windows(2).any(|w| w[1] <= w[0]) {
        eprintln!("error: --resolutions must increase");
        return 2;
    }
    let out = out.unwrap_or_else(|| Path::new("runs").join(format!("{}-window-converge", scene.name)));
    if let Err(e) = output::prepare_dir(&out, force, &["window_converge.json", "README.md"], &[]) {
        eprintln!("error: {e}");
        return 1;
    }
    let bar = spinner(false, "window searches");
    let mut levels = Vec::new();
    for &n in resolutions {
        bar.set_message(format!("window search at {n} cells across"));
        let mut overrides = args.set.clone();
        overrides.push(format!("resolution.particles_per_diameter={n}"));
        match crate::report::run_window(&args.scene, &overrides, &args.data_dir()) {
            Ok((_, w, wall)) => {
                say(
                    &bar,
                    format!(
                        "{n:>4} cells: v_cr {:?}, v_max {:?} m/s ({} runs, {wall:.0} s)",
                        w.v_cr_m_per_s,
                        w.v_max_m_per_s,
                        w.evaluations.len()
                    ),
                );
                levels.push(crate::report::WindowLevel::new(n, &w, wall));
            }
            Err(e) => {
                bar.finish_and_clear();
                eprintln!("error: at {n} cells: {e}");
                return 3;
            }
        }
    }
    bar.finish_and_clear();
    let written =
        output::write_json(&out.join("window_converge.json"), &levels).map_err(|e| e.to_string()).and_then(|_| {
            std::fs::write(out.join("README.md"), crate::report::window_converge_page(&scene, &levels))
                .map_err(|e| e.to_string())
        });
    if let Err(e) = written {
        eprintln!("error: {e}");
        return 1;
    }
    0
}

fn calibrate_cmd(args: &SceneArgs, out: Option<PathBuf>, resume: bool) -> i32 {
    let scene = match load_scene(args) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let out = out.unwrap_or_else(|| Path::new("runs").join(format!("{}-calibration", scene.name)));
    let problem =
        match crate::calibrate::Problem::from_file(&args.scene, &args.set, &args.data_dir(), &out.join("cache")) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: {e}");
                return 2;
            }
        };
    if !resume && let Err(e) = output::prepare_dir(&out, false, &[], &[]) {
        eprintln!("error: {e} (or pass --resume to continue the run there)");
        return 1;
    }
    let bar = spinner(false, "calibrating");
    let result = crate::report::calibration::run_problem(&args.scene, &args.set, problem, &out);
    bar.finish_and_clear();
    let run = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 3;
        }
    };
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
    0
}

fn shortcuts(args: &SceneArgs, speeds: &[f64], window: Option<&Path>, out: Option<PathBuf>, force: bool) -> i32 {
    use crate::study::shortcuts;
    let scene = match load_scene(args) {
        Ok(s) => s,
        Err(code) => return code,
    };
    if speeds.is_empty() || speeds.iter().any(|v| !(*v > 0.0 && *v <= 1e4)) {
        eprintln!("error: --speeds: every speed must lie in (0, 1e4] m/s");
        return 2;
    }
    let bisection = match window {
        None => None,
        Some(f) => {
            let runs = std::fs::read_to_string(f)
                .map_err(|e| e.to_string())
                .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).map_err(|e| e.to_string()))
                .and_then(|v| v["runs"].as_u64().ok_or_else(|| "field `runs`: missing or not a count".to_string()));
            match runs {
                Ok(r) => Some(shortcuts::bisection_row(&window_search::Settings::from_scene(&scene), r as usize)),
                Err(e) => {
                    eprintln!("error: {}: {e}", f.display());
                    return 2;
                }
            }
        }
    };
    let out = out.unwrap_or_else(|| Path::new("runs").join(format!("{}-shortcuts", scene.name)));
    if let Err(e) = output::prepare_dir(&out, force, &["shortcuts.json", "shortcuts.csv", "README.md"], &[]) {
        eprintln!("error: {e}");
        return 1;
    }
    let bar = spinner(false, "runs with and without each shortcut");
    let rows = shortcuts::measure(&scene, &args.scene, &args.data_dir(), speeds);
    bar.finish_and_clear();
    let rows = match rows {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 3;
        }
    };
    #[derive(Serialize)]
    struct File<'a> {
        scene: String,
        version: String,
        rows: &'a [shortcuts::Row],
        bisection: Option<shortcuts::BisectionRow>,
    }
    let file = File { scene: args.scene.display().to_string(), version: output::version(), rows: &rows, bisection };
    let written = output::write_json(&out.join("shortcuts.json"), &file).map_err(|e| e.to_string()).and_then(|_| {
        crate::report::write_shortcuts(&out, &scene, &rows, file.bisection.as_ref()).map_err(|e| e.to_string())
    });
    if let Err(e) = written {
        eprintln!("error: {e}");
        return 1;
    }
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
    0
}

fn stress(args: &SceneArgs, grid: &crate::study::stress::Grid, out: Option<PathBuf>, force: bool) -> i32 {
    let scene = match load_scene(args) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let variant = |v: f64, c: f64, n: u32, t: f64| {
        let mut s = scene.clone();
        s.particle.velocity_m_per_s = v;
        s.time.courant = c;
        s.resolution.particles_per_diameter = n;
        s.time.end_time_s = t;
        s.output.snapshot_interval_s = t;
        s.output.history_interval_s = t;
        s
    };
    for &v in &grid.speeds_m_per_s {
        for &c in &grid.courants {
            for &n in &grid.resolutions {
                for &t in &grid.end_times_s {
                    if let Err(e) = scene::resolve(&variant(v, c, n, t), &args.scene, &args.data_dir()) {
                        eprintln!("error: {e}");
                        return 2;
                    }
                }
            }
        }
    }
    let out = out.unwrap_or_else(|| Path::new("runs").join(format!("{}-stress", scene.name)));
    if let Err(e) = output::prepare_dir(&out, force, &["stress.json"], &[]) {
        eprintln!("error: {e}");
        return 1;
    }
    let plan_for = |v: f64, c: f64, n: u32, t: f64| {
        scene::resolve(&variant(v, c, n, t), &args.scene, &args.data_dir()).expect("checked above")
    };
    let bar = spinner(false, "stress grid");
    let cells = crate::study::stress::run(grid, &plan_for);
    bar.finish_and_clear();
    for c in &cells {
        eprintln!(
            "{:>6.0} m/s C={:<4} {:>3} cells {:>5.0} ns: {} ({} steps), energy {:.2e}{}, min pair {:.2} Δp, ρ/ρ0 [{:.2}, {:.2}], tensile {:.2}{}",
            c.speed_m_per_s,
            c.courant,
            c.particles_per_diameter,
            c.end_time_s * 1e9,
            c.status,
            c.steps,
            c.energy_error_over_initial_kinetic,
            if c.energy_closes { "" } else { " (over bound)" },
            c.min_pair_distance_over_spacing,
            c.min_density_ratio,
            c.max_density_ratio,
            c.max_tensile_fraction,
            c.diagnosis.as_ref().map_or(String::new(), |d| format!(" — {d}"))
        );
    }
    #[derive(Serialize)]
    struct StressFile<'a> {
        energy_bound: f64,
        grid: &'a crate::study::stress::Grid,
        version: String,
        cells: &'a [crate::study::stress::Cell],
    }
    let file = StressFile {
        energy_bound: crate::study::stress::ENERGY_BOUND,
        grid,
        version: output::version(),
        cells: &cells,
    };
    if let Err(e) = output::write_json(&out.join("stress.json"), &file) {
        eprintln!("error: {e}");
        return 1;
    }
    0
}
