//! Report pages, pinned by snapshots on small, deterministic runs (wall time and version are
//! passed in as fixed text), and the CI regression on the predicted window ends.

use super::common;
use coldspray::report;
use coldspray::scene::{Study, materials};
use coldspray::study::window;

/// The Case A page of a coarse 40 ns run: text, shape table (fixed decimals) and plan.
#[test]
fn case_a_page_is_pinned() {
    let plan =
        common::plan("studies/cu-steel-700.toml", &["resolution.particles_per_diameter=8", "time.end_time_s=40e-9"]);
    let c = coldspray::study::case_a::run(plan, 10e-9).unwrap();
    let page = report::case_a_page(&c, "test", "fixed");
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
