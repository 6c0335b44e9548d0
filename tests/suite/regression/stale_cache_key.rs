//! The calibration's evaluation cache key skipped the lattice (found in session 3, fixed in
//! `calibrate::plan_key`). `BodyPlan.lattice` is `#[serde(skip)]` so that summaries stay small,
//! and the key was the plan's JSON: two plans that differ only in where the particles sit — a
//! different `particle.gap_spacings`, which is calibratable — serialised to the same text, and the
//! second hit the first one's cached result. The key now carries a hash of every lattice.

use super::super::common;

#[test]
fn cache_key_covers_the_lattice() {
    use coldspray::calibrate::plan_key;
    let a = common::plan("studies/al-steel-window.toml", &["resolution.particles_per_diameter=8"]);
    let b = common::plan(
        "studies/al-steel-window.toml",
        &["resolution.particles_per_diameter=8", "particle.gap_spacings=12"],
    );
    assert_eq!(a.particle_count(), b.particle_count(), "same counts: only the lattice differs");
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap(),
        "the plan JSON alone cannot tell them apart"
    );
    assert_ne!(plan_key(&a), plan_key(&b));
    assert_eq!(plan_key(&a), plan_key(&a.clone()));
}
