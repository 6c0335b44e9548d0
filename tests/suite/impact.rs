//! Impact observables on cases with known answers, and the shortcuts of an impact run (exact free
//! flight, early stop on a decided rebound, conduction dropped) leaving the answer unchanged.

use super::common;
use coldspray::scene::{Study, materials};
use coldspray::sph::Simulation;
use coldspray::sph::tensor::Vec2;
use coldspray::study::impact::{self, Criteria, Surface};
use coldspray::study::{observables, shortcuts};

/// Two touching blocks: the upper block's bottom row is the contact surface. Lifting the block
/// rigidly by half a spacing makes the rebound distance exactly that.
#[test]
fn rebound_distance_is_the_lift_of_the_contact_surface() {
    let dp = 1e-6;
    let plan = common::two_blocks("cu_ofhc", 12, 4, 6, 2, dp, Vec2::zeros(), Some(Default::default()), 1e-9);
    let mut sim = Simulation::new(plan);
    let mut surface = Surface::new(sim.particles.len());
    let seen = surface.update(&sim);
    assert!(seen.touching && seen.interacting);
    assert_eq!(surface.ever.iter().filter(|e| **e).count(), 12, "the bottom row of the upper block");
    assert!(surface.rebound_distance(&sim) < 1e-15);
    let lift = 0.5 * dp;
    for i in sim.particles.bodies[0].range.clone() {
        sim.particles.state.x[i].y += lift;
    }
    let d = surface.rebound_distance(&sim);
    assert!((d - lift).abs() < 1e-9 * lift, "rebound distance {d:e} m for a lift of {lift:e} m");
}

/// Shape measures of the undeformed Case A scene: width and height ratios 1, no crater, particle
/// at rest relative to its initial velocity.
#[test]
fn shape_measures_of_the_undeformed_scene() {
    let sim = Simulation::new(common::plan("studies/cu-steel-700.toml", &["resolution.particles_per_diameter=12"]));
    let o = observables::impact(&sim);
    assert!((o.flattening_ratio - 1.0).abs() < 1e-12);
    assert!((o.height_ratio - 1.0).abs() < 1e-12);
    assert_eq!(o.crater_depth_m, 0.0);
    assert!((o.particle_velocity_m_per_s[1] + 700.0).abs() < 1e-9);
    assert!(
        observables::attached(&sim, observables::PARTICLE).iter().filter(|a| **a).count()
            == sim.plan.bodies[0].particles
    );
}

/// Every shortcut of the Case B study (free flight coasted exactly, early stop on a decided
/// rebound, heat conduction dropped) at two speeds, 10 cells across: each leaves the outcome
/// unchanged, free flight also the rebound distance within `shortcuts::TOLERANCE` (5 %) of the run
/// without it (the early stop's rebound distance is an extrapolation and dropped conduction a
/// modelling choice: their changes are reported, not bounded), and the first two save steps.
#[test]
fn shortcuts_stay_within_their_tolerance() {
    let path = common::root("studies/al-steel-window.toml");
    let study =
        Study::load(&path, &["resolution.particles_per_diameter=10".into()], &materials::default_data_dir()).unwrap();
    let rows = shortcuts::measure(&study, &[450.0, 900.0]).unwrap();
    assert_eq!(rows.len(), 6, "three shortcuts at two speeds");
    for r in &rows {
        eprintln!("{r:?}");
        assert!(r.within_tolerance, "{} at {} m/s: {r:?}", r.shortcut, r.speed_m_per_s);
        if r.shortcut != "no_heat_conduction" {
            assert!(r.steps_with < r.steps_without, "{} must save steps: {r:?}", r.shortcut);
        }
    }
}

#[test]
fn equal_elastic_bars_exchange_velocities() {
    let dp = 1e-6;
    let contact = Some(coldspray::sph::plan::Contact { viscosity: true, cohesive_zone: None });
    let mut plan = common::two_blocks("cu_ofhc", 8, 24, 24, 0, dp, Vec2::new(0.0, -200.0), contact, 60e-9);
    // Open a gap of one spacing so that the bars meet after a short free flight.
    for p in plan.bodies[0].lattice.positions.iter_mut() {
        p.y += dp;
    }
    let criteria = Criteria {
        judgement: impact::Judgement::ReboundDistance,
        observe_after_contact_s: 25e-9,
        threshold_spacings: 0.25,
        early_stop: false,
        skip_free_flight: true,
        ..Criteria::default()
    };
    let r = impact::run(plan, &criteria).unwrap();
    eprintln!("equal bars: restitution {:.3}, outcome {:?}", r.restitution, r.outcome);
    assert!(r.restitution.abs() < 0.1, "striker velocity / impact speed = {}", r.restitution);
}
