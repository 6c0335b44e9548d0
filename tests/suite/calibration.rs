//! Calibration: parameter recovery on a synthetic target, resume from the cache, and refusal of
//! parameters the scene does not use.

use super::common;
use coldspray::calibrate::{self, Problem};
use coldspray::report;
use coldspray::scene::{self, Study, materials};

fn problem(text: &str, cache: &std::path::Path) -> Problem {
    let path = common::root("studies/calibrate-cu-jc.toml");
    Problem::from_text(text, &path, &materials::default_data_dir(), cache).unwrap()
}

/// Targets made by the solver at A = 90 MPa (8 cells across, to keep the test short); a fit from
/// A = 200 MPa recovers A within 10 % (the shapes change by a few per cent per 10 % of A at
/// these speeds, and the coarse particle quantises them). A second run on the same cache
/// retraces the same points and runs no simulation.
#[test]
fn recovers_johnson_cook_a_and_resumes_from_cache() {
    let base = std::fs::read_to_string(common::root("studies/calibrate-cu-jc.toml"))
        .unwrap()
        .replace("particles_per_diameter = 10", "particles_per_diameter = 8");
    // Every target value set to 1, so that a residual (sim − 1)/1 returns sim.
    let mut base = base;
    for v in ["1.545712", "0.157438", "1.681910", "0.255916"] {
        base = base.replacen(&format!("value = {v}\n"), "value = 1.0\n", 1);
    }
    assert_eq!(base.matches("value = 1.0\n").count(), 4, "the study's four target values must be replaced");
    let cache = std::env::temp_dir().join(format!("coldspray-cal-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cache);
    std::fs::create_dir_all(&cache).unwrap();
    // Synthetic targets from the solver at the reference value.
    let reference = problem(&base, &cache);
    let truth = 90e6;
    let residual_at_unit = reference.residuals(&[truth]).unwrap();
    // residual = (sim − 1)/1 with value 1.0 in the file, so sim = residual + 1.
    let mut text = base.clone();
    for r in &residual_at_unit {
        text = text.replacen("value = 1.0\n", &format!("value = {:.12}\n", r + 1.0), 1);
    }
    let p = problem(&text.replace("max_iterations = 25", "max_iterations = 20"), &cache);
    let fit = calibrate::run(p).unwrap();
    let a = fit.best[0];
    eprintln!(
        "recovered A = {a:.4e} Pa (truth {truth:e}), cost {:.3e}, {} iterations, {:?}, intervals {:?}, warnings {:?}",
        fit.cost, fit.iterations, fit.stats, fit.intervals, fit.warnings
    );
    assert!((a - truth).abs() < 0.1 * truth, "recovered A = {a:e}");
    assert!(!fit.log.is_empty());
    let again = calibrate::run(problem(&text.replace("max_iterations = 25", "max_iterations = 20"), &cache)).unwrap();
    assert_eq!(again.best, fit.best);
    assert_eq!(again.stats.runs, 0, "a resumed run must find every point in the cache: {:?}", again.stats);
    // Replayed from the cache, it still reports what its simulations cost when they ran: the same
    // distinct simulations, and the same sum of their recorded wall times up to the order of the
    // additions (1e-12 relative; 70.917169714 against 70.91716971400001 s was seen).
    assert!(fit.stats.simulations > 0 && fit.stats.simulation_wall_s > 0.0, "{:?}", fit.stats);
    assert_eq!(again.stats.simulations, fit.stats.simulations);
    let (a, b) = (again.stats.simulation_wall_s, fit.stats.simulation_wall_s);
    assert!((a - b).abs() <= 1e-12 * b, "replayed cost {a} s against {b} s");
    let _ = std::fs::remove_dir_all(&cache);
}

/// A parameter of a term the scene does not use, or an unknown path, is an error naming it, raised
/// when the study is resolved (before any command runs).
#[test]
fn parameters_of_unused_terms_are_refused() {
    let base = std::fs::read_to_string(common::root("studies/calibrate-cu-jc.toml")).unwrap();
    let path = common::root("studies/calibrate-cu-jc.toml");
    for (bad, needle) in [
        ("materials.cu_ofhc.johnson_cook.a_pa", "contact.cohesive_zone.sigma0_pa"),
        ("materials.cu_ofhc.johnson_cook.a_pa", "materials.al_pure.johnson_cook.a_pa"),
        ("materials.cu_ofhc.johnson_cook.a_pa", "particle.colour"),
    ] {
        let text = base.replacen(&format!("path = \"{bad}\""), &format!("path = \"{needle}\""), 1);
        let err = Study::from_scene(scene::parse(&path, &text, &[]).unwrap(), &path, &materials::default_data_dir())
            .expect_err("the study must be refused when it is resolved")
            .to_string();
        assert!(err.contains("calibration.parameters[0]") && err.contains("calibrate-cu-jc.toml"), "{err}");
    }
}

/// Known case of the continuous window ends: with a rebound distance linear in speed on each
/// side of the window, the interpolated ends are the exact zeros of the margin (412.7 and
/// 640.3 m/s), where the bisection midpoints are only within ±5 m/s; with no deposit anywhere
/// both ends sit at the speed of smallest margin and that margin is reported.
#[test]
fn smooth_window_ends_are_the_margin_zeros() {
    use coldspray::study::window::{WindowSettings, search};
    let settings = WindowSettings { from_m_per_s: 300.0, to_m_per_s: 1200.0, scan_points: 7, tolerance_m_per_s: 5.0 };
    let (v1, v2) = (412.7, 640.3);
    let eval = |vs: &[f64]| -> Result<_, ()> {
        Ok(vs.iter().map(|&v| common::judged(v, 1.0 + ((v1 - v).max(v - v2)) / 100.0)).collect())
    };
    let w = search(&settings, &eval).unwrap();
    let ends = w.smooth_ends();
    eprintln!("bisection {:?} {:?}, smooth {ends:?}", w.v_cr_m_per_s, w.v_max_m_per_s);
    assert!((ends.v_cr_m_per_s - v1).abs() < 1e-9 && (ends.v_max_m_per_s - v2).abs() < 1e-9, "{ends:?}");
    assert_eq!(ends.missing_margin, 0.0);
    assert!((w.v_cr_m_per_s.unwrap() - v1).abs() <= 5.0 && (w.v_max_m_per_s.unwrap() - v2).abs() <= 5.0);
    let none = |vs: &[f64]| -> Result<_, ()> {
        Ok(vs.iter().map(|&v| common::judged(v, 1.1 + (v - 700.0).abs() / 1000.0)).collect())
    };
    let ends = search(&settings, &none).unwrap().smooth_ends();
    assert_eq!((ends.v_cr_m_per_s, ends.v_max_m_per_s), (750.0, 750.0), "{ends:?}");
    assert!((ends.missing_margin - 0.15).abs() < 1e-12, "{ends:?}");
}

/// The Halton design of the multi-start: first points in bases 2 and 3.
#[test]
fn halton_design_points() {
    let expect = [[0.5, 1.0 / 3.0], [0.25, 2.0 / 3.0], [0.75, 1.0 / 9.0], [0.125, 4.0 / 9.0]];
    for (k, e) in expect.iter().enumerate() {
        let p = calibrate::halton(k as u32 + 1, 2);
        assert!((p[0] - e[0]).abs() < 1e-15 && (p[1] - e[1]).abs() < 1e-15, "point {}: {p:?}", k + 1);
    }
}

/// Parameter recovery of the cohesive zone. Target: the rebound distance at 500 m/s made by the
/// solver at σ0 = 3e7 Pa (δc = 1e-6 m) at 8 cells across; a Nelder–Mead fit of log σ0 from
/// 1.8e7 Pa recovers σ0 within 15 %. Only σ0 is fitted, δc held (rebound data see the pair mostly
/// through the work of adhesion σ0 δc, so both from one number is not identified). The bracket
/// [1.5e7, 5e7] Pa is where the rebound distance falls steadily with σ0 on the energy-consistent
/// contact (8 cells, 500 m/s: 6.6e-7 / 5.8e-7 / 4.2e-7 / 2.9e-7 / 1.7e-7 m at 1.5 / 2 / 3 / 4 /
/// 5e7 Pa), seen while choosing this test; above it the distance is rough (1.5e-7, 2.8e-7,
/// 2.0e-7 m at 7e7, 1e8, 1.4e8), and at 800 m/s it hardly moves (2.9–3.1e-6 m from 2e7 to
/// 1.4e8 Pa). On the old contact the test used σ0 = 1.4e8 with targets at 500 and 800 m/s; there
/// the fit now stops at 4.7e7 Pa (cost 1.9e-3): the recovery depends on the physics it runs on.
/// Judged by the seed's rebound-distance rule (100 ns after contact), the quantity measured.
#[test]
fn recovers_cohesive_strength_from_rebound_distances() {
    let study = std::fs::read_to_string(common::root("studies/al-steel-window-strong-adhesion.toml"))
        .unwrap()
        .replace("particles_per_diameter = 16", "particles_per_diameter = 8")
        .replace("[deposition]\n", "[deposition]\njudgement = \"rebound_distance\"\n");
    assert!(
        study.contains("judgement = \"rebound_distance\""),
        "the seed's judgement, whose rebound distance is the target"
    );
    let text = format!(
        "{study}\n[calibration]\nmax_iterations = 10\n\n[[calibration.parameters]]\npath = \"contact.cohesive_zone.sigma0_pa\"\nmin = 1.5e7\nmax = 5e7\nlog = true\nstart = 1.8e7\n\n\
         [[calibration.targets]]\nspeed_m_per_s = 500\nobservable = \"rebound_distance_m\"\nvalue = 1.0\nsource = \"synthetic\"\n"
    );
    let cache = std::env::temp_dir().join(format!("coldspray-cal-cz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cache);
    std::fs::create_dir_all(&cache).unwrap();
    let path = common::root("studies/al-steel-window-strong-adhesion.toml");
    let mut p = Problem::from_text(&text, &path, &materials::default_data_dir(), &cache).unwrap();
    let truth = 3e7;
    let at_truth = p.evaluate(&[truth]).unwrap().simulated;
    for (t, v) in p.targets.iter_mut().zip(&at_truth) {
        t.value = *v;
    }
    let fit = calibrate::run(p).unwrap();
    eprintln!(
        "targets {at_truth:?}; recovered sigma0 = {:.4e} Pa (truth {truth:e}), cost {:.3e}, {} iterations, {:?}, intervals {:?}, warnings {:?}",
        fit.best[0], fit.cost, fit.iterations, fit.stats, fit.intervals, fit.warnings
    );
    assert!((fit.best[0] - truth).abs() < 0.15 * truth, "recovered sigma0 = {:e}", fit.best[0]);
    // The calibration page of this run, pinned (wall times and version fixed), and its files.
    let mut fit = fit;
    fit.stats.simulation_wall_s = 0.0;
    let run = report::calibration::CalibrationRun {
        study: "cohesive recovery test".into(),
        name: "recovery".into(),
        description: "σ0 from a synthetic rebound distance at 500 m/s, 8 cells".into(),
        particles_per_diameter: 8,
        wall_time_s: 0.0,
        version: "test".into(),
        result: fit,
    };
    insta::assert_snapshot!("calibration_page", report::calibration::calibration_page(&run));
    report::calibration::write(&cache.join("report"), &run).unwrap();
    for f in ["calibration.json", "iterations.csv", "README.md", "cost.png", "cost.svg", "traces.png", "traces.svg"] {
        assert!(cache.join("report").join(f).is_file(), "{f} written");
    }
    let _ = std::fs::remove_dir_all(&cache);
}

/// The particle swarm (global search) on the Johnson–Cook problem at 8 cells, 4 particles, 3
/// iterations, seed 7: the best point stays in the box, the best cost never rises from one
/// iteration to the next, and a second run with the same seed retraces it from the cache
/// (same best point, no simulation).
#[test]
fn particle_swarm_is_seeded_and_resumable() {
    let text = std::fs::read_to_string(common::root("studies/calibrate-cu-jc.toml"))
        .unwrap()
        .replace("particles_per_diameter = 10", "particles_per_diameter = 8")
        .replace(
            "solver = \"nelder_mead\"\nmax_iterations = 25",
            "solver = \"particle_swarm\"\nmax_iterations = 3\nswarm_size = 4\nseed = 7",
        );
    assert!(text.contains("particle_swarm"), "the study's solver line must be replaced");
    let cache = std::env::temp_dir().join(format!("coldspray-cal-pso-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cache);
    let fit = calibrate::run(problem(&text, &cache)).unwrap();
    eprintln!("swarm: best {:?}, cost {:.3e}, {:?}, log {:?}", fit.best, fit.cost, fit.stats, fit.log);
    assert!(fit.best[0] >= 30e6 && fit.best[0] <= 400e6, "{:?}", fit.best);
    assert!(fit.log.windows(2).all(|w| w[1].cost <= w[0].cost), "best cost rose: {:?}", fit.log);
    let again = calibrate::run(problem(&text, &cache)).unwrap();
    assert_eq!(again.best, fit.best);
    assert_eq!(again.stats.runs, 0, "{:?}", again.stats);
    let _ = std::fs::remove_dir_all(&cache);
}

/// A profile target: a SYNTHETIC profile made of the solver's own particle boundary (Cu at
/// 700 m/s, A = 90 MPa, 8 cells, 40 ns after contact) is matched exactly at A = 90 MPa
/// (residual 0) and missed at A = 200 MPa (the harder particle flattens less); a profile target
/// without its file is refused naming the field.
#[test]
fn profile_target_is_zero_on_its_own_boundary() {
    use coldspray::study::{impact, observables, profile};
    let dir = std::env::temp_dir().join(format!("coldspray-cal-profile-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let plan = common::plan(
        "studies/calibrate-cu-jc.toml",
        &["resolution.particles_per_diameter=8", "particle.velocity_m_per_s=700"],
    );
    let body = &plan.bodies[observables::PARTICLE];
    let d = body.width_m();
    let (sim, _) = impact::run_past_contact(plan, 40e-9, true).unwrap();
    let points: Vec<String> =
        profile::boundary(&sim, observables::PARTICLE, d).iter().map(|q| format!("[{:e}, {:e}]", q.x, q.y)).collect();
    let file = dir.join("profile.toml");
    std::fs::write(
        &file,
        format!(
            "source = \"synthetic\"\ncitation = \"none: this solver\"\nfigure = \"none\"\ntime_s = 40e-9\nbody = \"particle\"\nobtained = \"synthetic\"\ndiameter_m = 25e-6\npoints = [{}]\n",
            points.join(", ")
        ),
    )
    .unwrap();
    let base = std::fs::read_to_string(common::root("studies/calibrate-cu-jc.toml"))
        .unwrap()
        .replace("particles_per_diameter = 10", "particles_per_diameter = 8");
    let head = &base[..base.find("[[calibration.targets]]").unwrap()];
    let target = |profile: &str| {
        format!(
            "{head}[[calibration.targets]]\nspeed_m_per_s = 700\nobservable = \"profile_mean_distance_over_d\"\n{profile}source = \"synthetic\"\n"
        )
    };
    let text = target(&format!("profile = \"{}\"\n", file.display()));
    let p = problem(&text, &dir.join("cache"));
    std::fs::create_dir_all(dir.join("cache")).unwrap();
    let at_truth = p.residuals(&[90e6]).unwrap();
    let off = p.residuals(&[200e6]).unwrap();
    eprintln!("profile residual at 90 MPa {at_truth:?}, at 200 MPa {off:?}");
    assert_eq!(at_truth, vec![0.0]);
    assert!(off[0] > 0.1, "a harder particle must miss the profile: {off:?}");
    let path = common::root("studies/calibrate-cu-jc.toml");
    let err = Problem::from_text(&target(""), &path, &materials::default_data_dir(), &dir.join("cache"))
        .err()
        .expect("a profile target without a file must be refused")
        .to_string();
    assert!(err.contains("calibration.targets[0].profile"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
