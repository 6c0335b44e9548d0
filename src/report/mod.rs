//! Reports: regenerate `reports/` from the studies — one Markdown page per study, figures (PNG and
//! SVG), tables through polars with fixed precision, the resolved plan, resolution, wall time and
//! code version. Page text is produced by pure functions of the results so that snapshot tests
//! pin it (wall time and version are passed in).

pub mod calibration;
pub mod figures;

use crate::analytic::ar_model::ArModel;
use crate::output::{self, OutputError};
use crate::scene::{self, Study, materials};
use crate::sph::{Plan, SimulationError};
use crate::study::case_a::{CaseA, ShapeRow};
use crate::study::impact::Outcome;
use crate::study::observables::PARTICLE;
use crate::study::reference::{self, PublishedWindow};
use crate::study::window::{self as window_search, Window};
use polars::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Errors of report generation.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Scene(#[from] scene::SceneError),
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error("{0}")]
    Other(String),
}

/// The shape table as a polars frame.
pub fn shape_table(rows: &[ShapeRow]) -> PolarsResult<DataFrame> {
    let col = |name: &str, f: fn(&ShapeRow) -> f64| crate::study::table::float_column(name, rows, f);
    DataFrame::new_infer_height(vec![
        col("time_ns", |r| r.time_ns),
        col("flattening_ratio", |r| r.flattening_ratio),
        col("height_ratio", |r| r.height_ratio),
        col("crater_depth_um", |r| r.crater_depth_um),
        col("crater_width_um", |r| r.crater_width_um),
        col("contact_length_um", |r| r.contact_length_um),
        col("max_plastic_strain", |r| r.max_plastic_strain),
        col("max_temperature_k", |r| r.max_temperature_k),
    ])
}

/// The shape measures of the two geometries, one row per time both sampled: each measure as a
/// `_plane_strain` and an `_rz` column.
pub fn geometry_table(ps: &[ShapeRow], rz: &[ShapeRow]) -> PolarsResult<DataFrame> {
    let rows: Vec<(&ShapeRow, &ShapeRow)> =
        ps.iter().filter_map(|a| rz.iter().find(|b| (b.time_ns - a.time_ns).abs() < 1e-6).map(|b| (a, b))).collect();
    let mut cols = vec![crate::study::table::float_column("time_ns", &rows, |r| r.0.time_ns)];
    for (name, f) in SHAPE_MEASURES {
        cols.push(crate::study::table::float_column(&format!("{name}_plane_strain"), &rows, |r| f(r.0)));
        cols.push(crate::study::table::float_column(&format!("{name}_rz"), &rows, |r| f(r.1)));
    }
    DataFrame::new_infer_height(cols)
}

/// The measures set side by side by [`geometry_table`] and the comparison paragraph.
const SHAPE_MEASURES: [(&str, fn(&ShapeRow) -> f64); 5] = [
    ("flattening_ratio", |r| r.flattening_ratio),
    ("height_ratio", |r| r.height_ratio),
    ("crater_depth_um", |r| r.crater_depth_um),
    ("crater_width_um", |r| r.crater_width_um),
    ("max_plastic_strain", |r| r.max_plastic_strain),
];

/// A polars frame as a Markdown table, every float with `decimals` decimals.
pub fn markdown_table(df: &DataFrame, decimals: usize) -> String {
    markdown_table_with(df, |v| format!("{v:.decimals$}"))
}

/// A polars frame as a Markdown table, every finite float written by `float` (non-finite and
/// missing values as "—").
pub fn markdown_table_with(df: &DataFrame, float: impl Fn(f64) -> String) -> String {
    let names: Vec<String> = df.get_column_names().iter().map(|s| s.to_string()).collect();
    let mut out = format!("| {} |\n|{}\n", names.join(" | "), "---|".repeat(names.len()));
    for row in 0..df.height() {
        let cells: Vec<String> = df
            .columns()
            .iter()
            .map(|c| match c.get(row) {
                Ok(AnyValue::Float64(v)) if v.is_finite() => float(v),
                Ok(AnyValue::Float64(_)) | Ok(AnyValue::Null) => "—".to_string(),
                Ok(AnyValue::String(s)) => s.to_string(),
                Ok(v) => v.to_string(),
                Err(_) => "?".to_string(),
            })
            .collect();
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
    out
}

fn plan_block(plan: &Plan) -> String {
    format!(
        "```json\n{}\n```\n",
        serde_json::to_string_pretty(&serde_json::json!({ "passes": plan.passes(), "plan": plan }))
            .expect("plan serialises")
    )
}

/// The Case A page: the plane-strain run `c` and, when given, its axisymmetric twin `rz`
/// (`studies/cu-steel-700-rz.toml`) side by side.
pub fn case_a_page(c: &CaseA, rz: Option<&CaseA>, version: &str, wall: &str) -> String {
    let b = &c.plan.bodies[PARTICLE];
    let ppd = (c.plan.diameter_m(PARTICLE) / b.spacing_m).round();
    let table = shape_table(&c.rows).map(|df| markdown_table(&df, 3)).unwrap_or_default();
    let mut s = String::new();
    let _ = writeln!(s, "# Case A: 25 µm Cu on AISI 304 steel at 700 m/s\n");
    let _ = writeln!(
        s,
        "Regenerated by `coldspray report` from `studies/cu-steel-700.toml`. Code version {version}.\n\nResolution: {ppd} cells across the particle, h = {:.2} Δp; {} particles; {} steps to {:.0} ns; wall time {wall}. Energy balance closes to {:.1e} of the initial kinetic energy.\n",
        c.plan.smoothing_length_m / b.spacing_m,
        c.plan.particle_count(),
        c.steps,
        c.plan.time.end_time_s * 1e9,
        c.energy_error
    );
    let _ = writeln!(s, "Passes run each stage: {}.\n", c.plan.passes().join(", "));
    let _ = writeln!(
        s,
        "## Shape metrics\n\nFlattening ratio = splat width / initial diameter, height ratio = particle height / initial diameter (both on the particle's attached piece, fragments torn off by jetting left out); crater depth and width on the substrate's initial top surface; contact length = particle surface within contact range of the substrate.\n\n{table}"
    );
    let _ = writeln!(
        s,
        "![particle and substrate shapes coloured by plastic strain](shapes.png)\n\n![shape metrics against time](metrics.png)\n"
    );
    if let Some(rz) = rz {
        s.push_str(&geometry_section(c, rz));
    }
    let _ = writeln!(
        s,
        "## Against CTH (Dykhuizen et al. 1999)\n\nNo digitised CTH profile is available to us, so no boundary distance is reported; `coldspray compare` computes one for any profile file in the format of `reference-data/profiles/README.md`. Dykhuizen's qualitative findings (crater depth grows with speed, splat width is less sensitive, lengths scale with diameter, no melting) are checked by `coldspray trends` and asserted by the test suite at 12 cells across.\n"
    );
    let _ = writeln!(s, "## Resolved plan\n\n{}", plan_block(&c.plan));
    s
}

/// The section that sets plane strain and RZ side by side: run facts, the table at every sampled
/// time, and the change at the last common time.
fn geometry_section(ps: &CaseA, rz: &CaseA) -> String {
    let mut s = String::new();
    let b = &rz.plan.bodies[PARTICLE];
    let _ = writeln!(
        s,
        "## Plane strain and axisymmetric (RZ) side by side\n\nThe same scene as a sphere (`studies/cu-steel-700-rz.toml`, the geometry of the CTH calculations): {} cells across, h = {:.2} Δp; {} particles (the half r > 0) against {} in plane strain; {} steps; energy balance {:.1e} of the initial kinetic energy. In the figure `shapes_geometries.png` each panel shows plane strain on the left half (x < 0) and RZ on the right (x = r > 0), the same scale on both axes.\n",
        (rz.plan.diameter_m(PARTICLE) / b.spacing_m).round(),
        rz.plan.smoothing_length_m / b.spacing_m,
        rz.plan.particle_count(),
        ps.plan.particle_count(),
        rz.steps,
        rz.energy_error
    );
    let _ = writeln!(s, "![plane strain (left) and RZ (right) coloured by plastic strain](shapes_geometries.png)\n");
    if let Ok(df) = geometry_table(&ps.rows, &rz.rows) {
        s.push_str(&markdown_table(&df, 3));
        s.push('\n');
    }
    let last = ps
        .rows
        .iter()
        .rev()
        .find_map(|a| rz.rows.iter().find(|b| (b.time_ns - a.time_ns).abs() < 1e-6).map(|b| (a, b)));
    if let Some((a, b)) = last {
        let changes: Vec<String> = SHAPE_MEASURES
            .iter()
            .map(|(name, f)| {
                let (x, y) = (f(a), f(b));
                let rel = if x != 0.0 { format!("{:+.0} %", 100.0 * (y - x) / x) } else { "—".into() };
                format!("{name} {x:.3} → {y:.3} ({rel})")
            })
            .collect();
        let _ = writeln!(s, "What changes from plane strain to RZ at {:.0} ns: {}.\n", a.time_ns, changes.join("; "));
    }
    s
}

/// Frames of the two geometries merged for one figure: plane strain at x ≤ 0, RZ at x > 0, for
/// the times both sampled.
fn merged_frames(ps: &[figures::Frame], rz: &[figures::Frame]) -> Vec<figures::Frame> {
    ps.iter()
        .filter_map(|a| {
            let b = rz.iter().find(|b| (b.time_ns - a.time_ns).abs() < 1e-6)?;
            let points = a.points.iter().filter(|p| p.0 <= 0.0).chain(b.points.iter().filter(|p| p.0 > 0.0)).copied();
            Some(figures::Frame { time_ns: a.time_ns, points: points.collect() })
        })
        .collect()
}

/// Write the Case A report into `dir` (with the RZ twin `rz` side by side when given).
pub fn write_case_a(dir: &Path, c: &CaseA, rz: Option<&CaseA>) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(|e| ReportError::Other(format!("{}: {e}", dir.display())))?;
    let mut df = shape_table(&c.rows).map_err(|e| ReportError::Other(e.to_string()))?;
    crate::study::table::write_csv(&mut df, &dir.join("metrics.csv"), 6)
        .map_err(|e| ReportError::Other(e.to_string()))?;
    let every_50_ns = |frames: &[figures::Frame]| -> Vec<figures::Frame> {
        frames.iter().filter(|f| (f.time_ns / 50.0 - (f.time_ns / 50.0).round()).abs() < 1e-6).cloned().collect()
    };
    let frames = every_50_ns(&c.frames);
    let fig = |e: Box<dyn std::error::Error>| ReportError::Other(format!("figure: {e}"));
    let shapes_figure = |stem: &str, frames: &[figures::Frame]| {
        figures::both(
            &dir.join(stem),
            (1500, 720),
            |r| figures::shapes(r, frames, 3.0),
            |r| figures::shapes(r, frames, 3.0),
        )
        .map_err(fig)
    };
    if let Some(rz) = rz {
        shapes_figure("shapes_geometries", &merged_frames(&frames, &every_50_ns(&rz.frames)))?;
        let mut df = geometry_table(&c.rows, &rz.rows).map_err(|e| ReportError::Other(e.to_string()))?;
        crate::study::table::write_csv(&mut df, &dir.join("metrics_geometries.csv"), 6)
            .map_err(|e| ReportError::Other(e.to_string()))?;
    }
    shapes_figure("shapes", &frames)?;
    let pts = |f: &dyn Fn(&ShapeRow) -> f64| c.rows.iter().map(|r| (r.time_ns, f(r))).collect::<Vec<_>>();
    let d_um = c.plan.diameter_m(PARTICLE) * 1e6;
    let series = [
        ("flattening ratio", pts(&|r| r.flattening_ratio)),
        ("height ratio", pts(&|r| r.height_ratio)),
        ("crater depth / D", pts(&|r| r.crater_depth_um / d_um)),
        ("contact length / D", pts(&|r| r.contact_length_um / d_um)),
    ];
    figures::line_figure(&dir.join("metrics"), (1000, 600), "Case A shape metrics", "time (ns)", "ratio", &series)
        .map_err(fig)?;
    let page = case_a_page(
        c,
        rz,
        &output::version(),
        &format!("{:.0} s on {} threads", c.wall_time_s, rayon::current_num_threads()),
    );
    std::fs::write(dir.join("README.md"), page).map_err(|e| ReportError::Other(e.to_string()))?;
    Ok(())
}

/// The A−R reconstruction for the Case B pair, fitted to the published A−R window.
pub fn ar_reconstruction(data_dir: &Path) -> Result<(ArModel, Vec<PublishedWindow>), ReportError> {
    let al = materials::resolve(data_dir, "al_pure", None, Path::new("report"), "al_pure")?;
    let steel = materials::resolve(data_dir, "ss304", None, Path::new("report"), "ss304")?;
    let published = reference::published_windows(data_dir)?;
    let ar = published
        .iter()
        .find(|w| w.source == "wu_2006_ar")
        .ok_or_else(|| ReportError::Other("no A−R window in reference-data".into()))?;
    let (model, _) = ArModel::fit(reference::ar_inputs(&al, &steel, 25e-6), ar.v_cr_m_per_s, ar.v_max_m_per_s)
        .map_err(|e| ReportError::Other(e.to_string()))?;
    Ok((model, published))
}

/// A window end for a table: the value, or where it lies when the search range holds none.
fn show(v: Option<f64>, tol: f64, w: &Window, lower: bool) -> String {
    if let Some(v) = v {
        return format!("{v:.1} ± {tol:.1} m/s");
    }
    let edge = if lower { w.evaluations.first() } else { w.evaluations.last() };
    match edge {
        Some(e) if e.outcome == Outcome::Deposited => {
            format!("{} {:.0} m/s", if lower { "below" } else { "above" }, e.speed_m_per_s)
        }
        _ => "none in the range".to_string(),
    }
}

/// The window page for one or more window studies.
pub fn window_page(
    studies: &[(&Study, &Window)],
    model: &ArModel,
    published: &[PublishedWindow],
    empirical: &[(String, f64, f64)],
    version: &str,
    wall: &str,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Case B: deposition window of 25 µm Al on AISI 304 steel\n");
    let _ = writeln!(s, "Regenerated by `coldspray report`. Code version {version}; wall time {wall}.\n");
    let _ =
        writeln!(s, "| study | σ0 (Pa) | δc (m) | cells across | v_cr | v_max | runs |\n|---|---|---|---|---|---|---|");
    for (study, w) in studies {
        let (name, cz) = (&study.name, study.cohesive_zone());
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {} | {} | {} |",
            cz.map_or("—".into(), |c| format!("{:.3e}", c.sigma0_pa)),
            cz.map_or("—".into(), |c| format!("{:.3e}", c.delta_c_m)),
            study.particles_per_diameter(),
            show(w.v_cr_m_per_s, w.tolerance_m_per_s, w, true),
            show(w.v_max_m_per_s, w.tolerance_m_per_s, w, false),
            w.evaluations.len()
        );
    }
    let _ = writeln!(
        s,
        "\nPublished and reference windows:\n\n| source | method | v_cr (m/s) | v_max (m/s) |\n|---|---|---|---|"
    );
    for p in published {
        let _ = writeln!(s, "| {} | {} | {:.0} | {:.0} |", p.source, p.method, p.v_cr_m_per_s, p.v_max_m_per_s);
    }
    let (lo, hi) = model.window(50.0, 3000.0);
    let _ = writeln!(
        s,
        "| this project | A−R RECONSTRUCTION (fitted to the A−R row above: W = {:.1} J/m², v_b = {:.0} m/s) | {} | {} |",
        model.work_of_adhesion_j_per_m2,
        model.bonding_onset_m_per_s,
        lo.map_or("—".into(), |v| format!("{v:.0}")),
        hi.map_or("—".into(), |v| format!("{v:.0}"))
    );
    for (m, assadi, schmidt) in empirical {
        let _ = writeln!(
            s,
            "| empirical, {m} | Assadi 2003 / Schmidt 2006 critical velocity (inputs and constants UNVERIFIED, from memory) | {assadi:.0} / {schmidt:.0} | — |"
        );
    }
    let _ = writeln!(s, "\n![rebound distance against speed, published windows, A−R reconstruction](window.png)\n");
    for (study, w) in studies {
        let _ = writeln!(s, "## {}\n\n{}\n", study.name, study.description);
        let c = &study.criteria;
        match c.judgement {
            crate::study::impact::Judgement::ReboundDistance => {
                let _ = writeln!(
                    s,
                    "Deposition criterion (the seed's): rebound distance {:.0} ns after first contact above {:.2} lattice spacings with no bond left = rebounded (see `study::impact`).\n",
                    c.observe_after_contact_s * 1e9,
                    c.threshold_spacings
                );
                let _ = writeln!(
                    s,
                    "| speed (m/s) | outcome | rebound distance (µm) | restitution | bonded length (µm) | flattening | stopped early |\n|---|---|---|---|---|---|---|"
                );
                for e in &w.evaluations {
                    let _ = writeln!(
                        s,
                        "| {:.1} | {} | {:.3} | {:.3} | {:.2} | {:.3} | {} |",
                        e.speed_m_per_s,
                        e.outcome.name(),
                        e.rebound_distance_m * 1e6,
                        e.restitution,
                        e.bonded_length_m * 1e6,
                        e.flattening_ratio,
                        if e.stopped_early { "yes" } else { "no" }
                    );
                }
            }
            crate::study::impact::Judgement::Separation => {
                let unit = if study.plan.geometry == crate::sph::plan::Geometry::Axisymmetric { "J" } else { "J/m" };
                let _ = writeln!(
                    s,
                    "Deposition criterion: separation of the attached piece (see `study::separation`): rebounded when no bond holds it, nothing is in contact and it leaves faster than {} m/s; deposited when its kinetic energy is below the capacity of its intact bonds, at least {} of its contact is bonded and its velocity has reversed or decayed; detached (not deposited) when no bond has held it and it has not left for D/v + 2 D/c_L; undecided at {} × (D/v + D/c_L + δc/v_s) after contact. A_sim: work on bonds + capacity of the intact ones; R_sim: largest outward kinetic energy ({unit}).\n",
                    c.separation.speed_m_per_s, c.separation.min_bonded_fraction, c.separation.cap_factor,
                );
                let _ = writeln!(
                    s,
                    "| speed (m/s) | outcome | decided after (ns) | v_n (m/s) | A_sim ({unit}) | R_sim ({unit}) | bonded fraction | intact bonds | rebound distance (µm) | flattening |\n|---|---|---|---|---|---|---|---|---|---|"
                );
                for e in &w.evaluations {
                    let b = e.separation.unwrap_or_default();
                    let _ = writeln!(
                        s,
                        "| {:.1} | {} | {} | {:.2} | {:.3e} | {:.3e} | {:.2} | {} | {:.3} | {:.3} |",
                        e.speed_m_per_s,
                        e.outcome.name(),
                        b.decided_after_contact_s.map_or("—".into(), |t| format!("{:.1}", t * 1e9)),
                        b.normal_velocity_m_per_s,
                        b.adhesion_energy_j_per_m,
                        b.rebound_energy_j_per_m,
                        b.bonded_fraction,
                        b.intact_bonds,
                        e.rebound_distance_m * 1e6,
                        e.flattening_ratio,
                    );
                }
            }
        }
        for n in &w.notes {
            let _ = writeln!(s, "\nNote: {n}");
        }
        let _ = writeln!(s);
    }
    s
}

/// One level of a resolution ladder as a Markdown row: cells, particles, steps, wall time, then
/// `values` (already formatted, cells joined by " | ").
fn level_row(l: &crate::study::converge::Level, values: &str) -> String {
    format!("| {} | {} | {} | {:.1} | {values} |", l.particles_per_diameter, l.particles, l.steps, l.wall_time_s)
}

/// A row of a ladder in time: the Courant number leads.
fn time_level_row(l: &crate::study::converge::Level, values: &str) -> String {
    format!(
        "| {} | {} | {} | {} | {:.1} | {values} |",
        l.courant, l.particles_per_diameter, l.particles, l.steps, l.wall_time_s
    )
}

/// Four decimals in [0.1, 1e4), five significant digits in scientific notation elsewhere (lengths
/// in metres stay readable).
fn significant(v: f64) -> String {
    if v == 0.0 || (0.1..1e4).contains(&v.abs()) { format!("{v:.4}") } else { format!("{v:.4e}") }
}

/// The convergence page (README.md) and the Pareto figure `converge.png`/`.svg`: the error of
/// each observable against its Richardson estimate, against wall time, log–log (observables
/// without an estimate are left out of the figure and say why in the table).
/// `title` names the study and any `--set` overrides it ran with.
pub fn write_converge(dir: &Path, title: &str, c: &crate::study::converge::Convergence) -> Result<(), ReportError> {
    let when = if c.levels.iter().all(|l| l.contact_time_s.is_none()) {
        let end = c.levels.iter().map(|l| l.observed_at_s).fold(0.0, f64::max);
        format!("at the end of the run ({:.0} ns; the scene has no substrate to contact)", end * 1e9)
    } else {
        format!("{:.0} ns after first contact", c.after_contact_s * 1e9)
    };
    let in_time = c.refined == crate::study::converge::Refined::TimeStep;
    let (lead, what) = if in_time {
        (
            "| Courant number | cells across ",
            " A ladder in time: the estimate is this resolution's value as Δt → 0, and the errors are the time integrator's.",
        )
    } else {
        ("| cells across ", "")
    };
    let mut s = format!(
        "# Run time against error: {title}\n\nObservables {when}; code {}.{what}\n\n{lead}| particles | steps | wall (s) | {} |\n|---|---|---|---|{}{}\n",
        output::version(),
        c.observables.join(" | "),
        "---|".repeat(c.observables.len()),
        if in_time { "---|" } else { "" }
    );
    for l in &c.levels {
        let values: Vec<String> = l.values.iter().map(|&v| significant(v)).collect();
        let row = if in_time { time_level_row(l, &values.join(" | ")) } else { level_row(l, &values.join(" | ")) };
        let _ = writeln!(s, "{row}");
    }
    let _ = writeln!(
        s,
        "\n| observable | observed order | Richardson estimate | error of the two finest (% of the estimate) | note |\n|---|---|---|---|---|"
    );
    let opt = |v: Option<f64>| v.map_or("—".to_string(), significant);
    for e in &c.estimates {
        let k = e.errors.len();
        let rel = match (e.richardson, k >= 2) {
            (Some(est), true) if est != 0.0 => e.errors[k - 2..]
                .iter()
                .map(|err| err.map_or("—".into(), |x| format!("{:.2}", 100.0 * x / est.abs())))
                .collect::<Vec<String>>()
                .join(", "),
            _ => "—".into(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            e.observable,
            opt(e.observed_order),
            opt(e.richardson),
            rel,
            e.note
        );
    }
    let _ = writeln!(s, "\n![error against wall time](converge.png)");
    std::fs::write(dir.join("README.md"), s).map_err(|e| ReportError::Other(e.to_string()))?;
    let series: Vec<(String, Vec<(f64, f64)>)> = c
        .estimates
        .iter()
        .filter(|e| e.richardson.is_some())
        .map(|e| {
            let pts = c
                .levels
                .iter()
                .zip(&e.errors)
                .filter_map(|(l, err)| err.filter(|x| *x > 0.0).map(|x| (l.wall_time_s.log10(), x.log10())))
                .collect();
            (e.observable.to_string(), pts)
        })
        .collect();
    let (title, x, y) = ("Error against run time", "log10 wall time (s)", "log10 |value − Richardson estimate|");
    figures::line_figure(&dir.join("converge"), (900, 600), title, x, y, &series)
        .map_err(|e| ReportError::Other(format!("figure: {e}")))
}

pub use crate::study::window::WindowLevel;

/// The window convergence page: one row per resolution, ends with their tolerance, largest
/// change between successive resolutions.
pub fn window_converge_page(study: &Study, levels: &[WindowLevel]) -> String {
    let end = |v: Option<f64>| v.map_or("outside the range".to_string(), |v| format!("{v:.1}"));
    let mut s = format!(
        "# Window against resolution: {}\n\n{}\n\nCode {}. Ends are bisection midpoints known to ± the tolerance; \"interpolated\" is the continuous estimate used by calibration.\n\n| cells across | particles | runs | wall (s) | v_cr (m/s) | v_max (m/s) | ± (m/s) | v_max interpolated (m/s) |\n|---|---|---|---|---|---|---|---|\n",
        study.name,
        study.description,
        output::version()
    );
    for l in levels {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.0} | {} | {} | {} | {:.1} |",
            l.particles_per_diameter,
            l.particles,
            l.runs,
            l.wall_time_s,
            end(l.v_cr_m_per_s),
            end(l.v_max_m_per_s),
            l.tolerance_m_per_s,
            l.smooth.v_max_m_per_s
        );
    }
    let steps: Vec<String> = levels
        .windows(2)
        .filter_map(|w| {
            let d = w[1].v_max_m_per_s? - w[0].v_max_m_per_s?;
            Some(format!("{} → {} cells: {d:+.1} m/s", w[0].particles_per_diameter, w[1].particles_per_diameter))
        })
        .collect();
    if !steps.is_empty() {
        let _ = writeln!(s, "\nChange of v_max between successive resolutions: {}.", steps.join("; "));
    }
    s
}

/// The scaling table of `bench` (scaling.csv through polars) and its figure: time per step
/// against particle count at each thread count, log–log.
pub fn write_scaling(
    dir: &Path,
    rows: &[crate::study::bench::ScalingRow],
    threads: &[usize],
) -> Result<(), ReportError> {
    let other = |e: PolarsError| ReportError::Other(e.to_string());
    let col = |name: &str, f: &dyn Fn(&crate::study::bench::ScalingRow) -> f64| {
        crate::study::table::float_column(name, rows, f)
    };
    let mut cols = vec![
        col("particles_per_diameter", &|r| r.particles_per_diameter as f64),
        col("particles", &|r| r.bench.particles as f64),
        col("list_pairs", &|r| r.bench.list_pairs as f64),
        col("pair_visits_per_step", &|r| r.bench.pair_visits_per_step),
    ];
    for (k, t) in threads.iter().enumerate() {
        cols.push(col(&format!("seconds_per_step_{t}_threads"), &|r| r.bench.timings[k].seconds_per_step));
        cols.push(col(&format!("particle_steps_per_s_{t}_threads"), &|r| r.bench.timings[k].particle_steps_per_s));
    }
    let mut df = DataFrame::new_infer_height(cols).map_err(other)?;
    crate::study::table::write_csv(&mut df, &dir.join("scaling.csv"), 6).map_err(other)?;
    let series: Vec<(String, Vec<(f64, f64)>)> = threads
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let pts = rows
                .iter()
                .map(|r| ((r.bench.particles as f64).log10(), r.bench.timings[k].seconds_per_step.log10()))
                .collect();
            (format!("{t} thread(s)"), pts)
        })
        .collect();
    let (title, x, y) = ("Time per step against particle count", "log10 particles", "log10 seconds per step");
    figures::line_figure(&dir.join("scaling"), (900, 600), title, x, y, &series)
        .map_err(|e| ReportError::Other(format!("figure: {e}")))
}

/// The shortcut table (shortcuts.csv through polars, README.md with the same table).
pub fn write_shortcuts(
    dir: &Path,
    study: &Study,
    rows: &[crate::study::shortcuts::Row],
    bisection: Option<&crate::study::shortcuts::BisectionRow>,
) -> Result<(), ReportError> {
    use crate::study::shortcuts::Row;
    let other = |e: PolarsError| ReportError::Other(e.to_string());
    let f = |name: &str, g: fn(&Row) -> f64| crate::study::table::float_column(name, rows, g);
    let text = |name: &str, g: fn(&Row) -> String| Column::new(name.into(), rows.iter().map(g).collect::<Vec<_>>());
    let mut df = DataFrame::new_infer_height(vec![
        text("shortcut", |r| r.shortcut.to_string()),
        f("speed_m_per_s", |r| r.speed_m_per_s),
        f("steps_with", |r| r.steps_with as f64),
        f("steps_without", |r| r.steps_without as f64),
        f("steps_saved_fraction", |r| 1.0 - r.steps_with as f64 / r.steps_without as f64),
        f("wall_with_s", |r| r.wall_with_s),
        f("wall_without_s", |r| r.wall_without_s),
        f("wall_saved_fraction", |r| 1.0 - r.wall_with_s / r.wall_without_s),
        text("outcome_with", |r| r.outcome_with.name().to_string()),
        text("outcome_without", |r| r.outcome_without.name().to_string()),
        f("rebound_with_um", |r| r.rebound_with_m * 1e6),
        f("rebound_without_um", |r| r.rebound_without_m * 1e6),
        f("relative_change", |r| r.relative_change),
        f("tolerance", |r| r.tolerance.unwrap_or(f64::NAN)),
        text("within_tolerance", |r| if r.within_tolerance { "yes" } else { "NO" }.to_string()),
    ])
    .map_err(other)?;
    crate::study::table::write_csv(&mut df, &dir.join("shortcuts.csv"), 6).map_err(other)?;
    let mut page = format!(
        "# Shortcuts: time saved and change in the answer ({})\n\n{} particles across the diameter; code {}. Each row: the scene as written against one run without that shortcut (see `src/study/shortcuts.rs`). Relative change = |rebound distance with − without| / max(without, threshold). The early stop's answer is the outcome alone (decided exactly when it stops; its rebound distance is an extrapolation, error measured, no tolerance: \"—\").\n\n",
        study.name,
        study.particles_per_diameter(),
        output::version()
    );
    page.push_str(&markdown_table(&df, 3));
    if let Some(b) = bisection {
        let _ = write!(
            page,
            "\nBisection instead of a sweep: the window search took {} runs; a sweep resolving the ends to ± {} m/s needs {} runs: {:.0} % of the runs saved (ends equal to ± the tolerance by construction).\n",
            b.runs_bisection,
            b.tolerance_m_per_s,
            b.runs_sweep,
            100.0 * b.saved_fraction
        );
    }
    page.push_str("\nTerms off by plan: a scene without a cohesive zone, artificial stress or conduction runs no such pass and allocates none of its state (tests/suite/cohesion.rs, tests/suite/runs.rs count the passes).\n");
    std::fs::write(dir.join("README.md"), page).map_err(|e| ReportError::Other(e.to_string()))
}

/// The Case B reports of window searches already run (each with its wall time, s): every
/// study's window.json and evaluations.csv in `out/<name>/`, and the window page with its figure
/// in `out/al-steel-window/` (`wall_s`: the searches' total wall time, for the page).
pub fn write_windows(
    out: &Path,
    data_dir: &Path,
    studies: &[(Study, Window, f64)],
    wall_s: f64,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    for (study, w, wall) in studies {
        let dir = out.join(&study.name);
        std::fs::create_dir_all(&dir).map_err(|e| ReportError::Other(e.to_string()))?;
        output::write_json(&dir.join("window.json"), &window_search::file(study, w, *wall))?;
        let mut df = crate::study::table::impacts(&w.evaluations).map_err(|e| ReportError::Other(e.to_string()))?;
        crate::study::table::write_csv(&mut df, &dir.join("evaluations.csv"), 6)
            .map_err(|e| ReportError::Other(e.to_string()))?;
        written.push(dir);
    }
    let (model, published) = ar_reconstruction(data_dir)?;
    let empirical: Vec<(String, f64, f64)> = ["al_pure"]
        .iter()
        .map(|m| {
            reference::empirical_critical(data_dir, m)
                .map(|e| (m.to_string(), e.assadi_2003_m_per_s, e.schmidt_2006_m_per_s))
        })
        .collect::<Result<_, _>>()?;
    let dir = out.join("al-steel-window");
    let series: Vec<figures::WindowSeries> = studies
        .iter()
        .map(|(study, w, _)| figures::WindowSeries {
            name: study.name.as_str(),
            points: w
                .evaluations
                .iter()
                .map(|e| (e.speed_m_per_s, e.rebound_distance_m * 1e6, e.outcome == Outcome::Deposited))
                .collect(),
        })
        .collect();
    let bars: Vec<(String, f64, f64)> =
        published.iter().map(|p| (p.source.clone(), p.v_cr_m_per_s, p.v_max_m_per_s)).collect();
    let curve: Vec<(f64, f64)> = (250..=1250).step_by(5).map(|v| (v as f64, model.a_minus_r(v as f64) * 1e9)).collect();
    let fig = |e: Box<dyn std::error::Error>| ReportError::Other(format!("figure: {e}"));
    figures::both(
        &dir.join("window"),
        (1100, 900),
        |r| figures::window(r, &series, &bars, &curve),
        |r| figures::window(r, &series, &bars, &curve),
    )
    .map_err(fig)?;
    let refs: Vec<(&Study, &Window)> = studies.iter().map(|(s, w, _)| (s, w)).collect();
    let page = window_page(&refs, &model, &published, &empirical, &output::version(), &format!("{wall_s:.0} s"));
    std::fs::write(dir.join("README.md"), page).map_err(|e| ReportError::Other(e.to_string()))?;
    Ok(written)
}

/// The Taylor-bar page: the 42CrMo4 bar's resolution ladder (`c`, following [`TAYLOR_OBSERVABLES`]
/// in that order) beside the published DynELA and Abaqus results, and the copper bar's run.
pub fn taylor_page(
    c: &crate::study::converge::Convergence,
    reference: &crate::study::reference::TaylorReference,
    copper: Option<&crate::study::observables::Bar>,
    version: &str,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Taylor bars in RZ\n\nRegenerated by `coldspray report --only taylor`. Code version {version}.\n\n## 42CrMo4 bar against DynELA and Abaqus\n\n`studies/taylor-42crmo4-rz.toml`: 32.4 × 6.4 mm at 287 m/s onto a rigid frictionless wall, measured at {:.0} µs (the references: 80 µs). Published: {}.\n",
        c.levels.iter().map(|l| l.observed_at_s).fold(0.0, f64::max) * 1e6,
        reference.citation
    );
    let _ = writeln!(
        s,
        "| cells across | particles | steps | wall (s) | final length (mm) | impact-face diameter (mm) | face-centre ε_p | face-centre T (°C) |\n|---|---|---|---|---|---|---|---|"
    );
    let mm = |v: f64| format!("{:.3}", v * 1e3);
    let row = |v: &[f64]| format!("{} | {} | {:.2} | {:.0}", mm(v[0]), mm(v[1]), v[2], v[3] - 273.15);
    for l in &c.levels {
        let _ = writeln!(s, "{}", level_row(l, &row(&l.values)));
    }
    let est: Vec<String> = c
        .estimates
        .iter()
        .enumerate()
        .map(|(k, e)| match (e.richardson, e.observed_order, k) {
            // Below order 0.5 the extrapolation leans on a slope the ladder barely shows.
            (Some(_), Some(p), _) if p < 0.5 => format!("— (order {p:.2})"),
            (Some(v), _, 0 | 1) => mm(v),
            (Some(v), _, 2) => format!("{v:.2}"),
            (Some(v), _, _) => format!("{:.0}", v - 273.15),
            (None, _, _) => "—".into(),
        })
        .collect();
    if est.len() == 4 {
        let _ = writeln!(s, "| Richardson estimate | | | | {} |", est.join(" | "));
    }
    for r in &reference.results {
        let _ = writeln!(
            s,
            "| {} (published) | | | | {} |",
            r.code,
            row(&[
                r.final_length_m,
                r.impact_face_diameter_m,
                r.face_centre_plastic_strain,
                r.face_centre_temperature_k
            ])
        );
    }
    if let Some(finest) = c.levels.last() {
        let diffs: Vec<String> = reference
            .results
            .iter()
            .map(|r| {
                format!(
                    "length {:+.2} %, face {:+.1} % against {}",
                    100.0 * (finest.values[0] / r.final_length_m - 1.0),
                    100.0 * (finest.values[1] / r.impact_face_diameter_m - 1.0),
                    r.code
                )
            })
            .collect();
        let _ = writeln!(s, "\nAt {} cells: {}.", finest.particles_per_diameter, diffs.join("; "));
    }
    let notes: Vec<String> = c
        .estimates
        .iter()
        .map(|e| {
            let order = e.observed_order.map_or("—".into(), |p| format!("{p:.2}"));
            format!(
                "{}: observed order {order}{}",
                e.observable,
                if e.note.is_empty() { String::new() } else { format!(" ({})", e.note) }
            )
        })
        .collect();
    let _ = writeln!(
        s,
        "{}. A Richardson estimate is shown only where the observed order is at least 0.5.\n\nThe references ran a 5 × 50 mesh and agree with each other; they are not a converged solution. The face-centre values are those of the particle of the initial lowest row nearest the axis, the analogue of the references' centre element; they do not converge here (see `studies/README.md`).\n",
        notes.join("; ")
    );
    if let Some(b) = copper {
        let _ = writeln!(
            s,
            "## OFHC copper bar\n\n`studies/taylor-cu-rz.toml` (Johnson & Cook 1983 constants): 25.4 × 7.62 mm at 190 m/s onto a rigid frictionless wall, at the end of the study. No measured shape of this bar is held in `reference-data/`, so none is compared.\n\n| final length (mm) | L / L0 | impact-face diameter (mm) | largest ε_p | face-centre ε_p | face-centre T (°C) |\n|---|---|---|---|---|---|\n| {} | {:.4} | {} | {:.2} | {:.2} | {} |\n",
            mm(b.length_m),
            b.length_m / b.initial_length_m,
            mm(b.impact_face_diameter_m),
            b.max_plastic_strain,
            b.face_centre_plastic_strain,
            b.face_centre_temperature_k.map_or("—".into(), |t| format!("{:.0}", t - 273.15))
        );
    }
    s
}

/// The observables of the Taylor ladder, in the order [`taylor_page`] reads them.
pub const TAYLOR_OBSERVABLES: [&str; 4] =
    ["bar_length_m", "impact_face_diameter_m", "face_centre_plastic_strain", "face_centre_temperature_k"];
