//! Report pages, pinned by snapshots on small, deterministic runs (wall time and version are
//! passed in as fixed text), and the CI regression on the predicted window ends.

use super::common;
use coldspray::report;
use coldspray::scene::{Study, materials};
use coldspray::study::window;

/// The Case A page of a coarse 80 ns run (35 ns past contact) in both geometries: text, shape tables (fixed
/// decimals), the comparison and the plan.
#[test]
fn case_a_page_is_pinned() {
    let coarse = ["resolution.particles_per_diameter=8", "time.end_time_s=80e-9"];
    let run = |study: &str| coldspray::study::case_a::run(common::plan(study, &coarse), 20e-9).unwrap();
    let (c, rz) = (run("studies/cu-steel-700.toml"), run("studies/cu-steel-700-rz.toml"));
    let page = report::case_a_page(&c, Some(&rz), "test", "fixed");
    insta::assert_snapshot!("case_a_page", page);
}

/// The window page of a coarse three-speed search of both Case B studies.
#[test]
fn window_page_is_pinned() {
    let dir = materials::default_data_dir();
    let (model, published) = report::ar_reconstruction(&dir).unwrap();
    let mut studies = Vec::new();
    for name in ["al-steel-window", "al-steel-window-strong-adhesion"] {
        let path = common::root(&format!("studies/{name}.toml"));
        let overrides = [
            "resolution.particles_per_diameter=8",
            "window.from_m_per_s=300",
            "window.to_m_per_s=900",
            "window.scan_points=3",
            "window.tolerance_m_per_s=50",
        ]
        .map(String::from);
        let study = Study::load(&path, &overrides, &dir).unwrap();
        let w = window::run(&study, &|_| {}).unwrap();
        studies.push((study, w));
    }
    let refs: Vec<_> = studies.iter().map(|(s, w)| (s, w)).collect();
    let page = report::window_page(&refs, &model, &published, &[("al_pure".into(), 681.6, 572.2)], "test", "fixed");
    insta::assert_snapshot!("window_page", page);
}

/// The Taylor page of a coarse ladder (8, 12, 16 cells across, 20 µs of the 42CrMo4 bar) beside
/// the published results: table, estimates (shown only from order 0.5), notes.
#[test]
fn taylor_page_is_pinned() {
    let levels = [8u32, 12, 16];
    let plan_for = |n: u32| {
        common::plan(
            "studies/taylor-42crmo4-rz.toml",
            &[&format!("resolution.particles_per_diameter={n}"), "time.end_time_s=20e-6"],
        )
    };
    let followed: Vec<_> =
        report::TAYLOR_OBSERVABLES.iter().map(|n| coldspray::study::observables::named(n).unwrap()).collect();
    let mut c = coldspray::study::converge::run(&levels, 20e-6, &followed, &plan_for).unwrap();
    for l in &mut c.levels {
        l.wall_time_s = 0.0;
    }
    let reference = coldspray::study::reference::taylor_42crmo4(&materials::default_data_dir()).unwrap();
    insta::assert_snapshot!("taylor_page", report::taylor_page(&c, &reference, None, "test"));
}
