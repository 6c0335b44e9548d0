//! Helpers shared by the suite.

use coldspray::scene::geometry;
use coldspray::scene::{self, materials};
use coldspray::sph::material::{Material, Strength};
use coldspray::sph::plan::{self, BodyPlan};
use coldspray::sph::tensor::Vec2;
use coldspray::sph::{Plan, Simulation};
use std::path::{Path, PathBuf};

/// Path of a file relative to the crate root.
pub fn root(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Resolve a scene file (relative to the crate root) with overrides.
pub fn plan(rel: &str, overrides: &[&str]) -> Plan {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let (_, plan) = scene::load_plan(&root(rel), &overrides, &materials::default_data_dir())
        .unwrap_or_else(|e| panic!("scene {rel} should resolve: {e}"));
    plan
}

/// A reference material by name, optionally made purely elastic.
pub fn material(name: &str, elastic: bool) -> Material {
    let mut m = materials::resolve(&materials::default_data_dir(), name, None, Path::new("test"), "test")
        .unwrap_or_else(|e| panic!("material {name}: {e}"));
    if elastic {
        m.strength = Strength::Elastic { shear_modulus_pa: m.shear_modulus() };
    }
    m
}

/// Run `steps` steps of a plan (or until it ends).
pub fn run_steps(plan: Plan, steps: u64) -> Simulation {
    let mut sim = Simulation::new(plan);
    while sim.step < steps && !sim.finished() {
        sim.step().unwrap_or_else(|e| panic!("run failed: {e}"));
    }
    sim
}

/// The suite's usual time control: Courant 0.3, acceleration factor 0.25, drift guard 5 %.
pub fn time_control(end_time_s: f64, max_steps: u64) -> plan::TimeControl {
    plan::TimeControl {
        end_time_s,
        courant: 0.3,
        acceleration_factor: 0.25,
        max_steps,
        max_energy_drift: 0.05,
        integrator: Default::default(),
    }
}

/// A plan of one body at rest or moving as given, with the suite's usual controls: Courant 0.3,
/// acceleration factor 0.25, up to 10 million steps, drift guard 5 %, artificial viscosity
/// α = β = 1, output only at the end; nothing else switched on (tests set what they need).
pub fn single_body_plan(name: &str, geometry: plan::Geometry, body: BodyPlan, h: f64, end_time_s: f64) -> Plan {
    Plan {
        geometry,
        axis_images: Default::default(),
        axis_guard: Default::default(),
        spall_model: Default::default(),
        name: name.into(),
        smoothing_length_m: h,
        bodies: vec![body],
        time: time_control(end_time_s, 10_000_000),
        output: plan::OutputControl { snapshot_interval_s: end_time_s, history_interval_s: end_time_s },
        artificial_viscosity: Some(plan::ArtificialViscosity { alpha: 1.0, beta: 1.0, eta_sq: 0.01, balsara: false }),
        artificial_stress: None,
        thermal: None,
        contact: None,
        wall: None,
    }
}

/// Two elastic rectangular blocks of `nx` columns, one on the other and touching (surface rows one
/// spacing `dp` apart): body 0 ("particle") of `ny_top` rows above body 1 ("substrate") of
/// `ny_bottom` rows whose lowest `fixed_rows` are fixed. Body 0 moves at `v_top`.
#[allow(clippy::too_many_arguments)]
pub fn two_blocks(
    material: &str,
    nx: usize,
    ny_top: usize,
    ny_bottom: usize,
    fixed_rows: usize,
    dp: f64,
    v_top: Vec2,
    contact: Option<plan::Contact>,
    end_time_s: f64,
) -> Plan {
    let m = material_of(material);
    let top = geometry::rectangle(Vec2::new(0.0, 0.0), nx, ny_top, dp, 0);
    let bottom = geometry::rectangle(Vec2::new(0.0, -(ny_bottom as f64) * dp), nx, ny_bottom, dp, fixed_rows);
    Plan {
        geometry: coldspray::sph::plan::Geometry::PlaneStrain,
        axis_images: Default::default(),
        axis_guard: Default::default(),
        spall_model: Default::default(),
        name: "two-blocks".into(),
        smoothing_length_m: 1.3 * dp,
        bodies: vec![
            BodyPlan::new("particle", m.clone(), dp, top, v_top, 293.0),
            BodyPlan::new("substrate", m, dp, bottom, Vec2::zeros(), 293.0),
        ],
        time: time_control(end_time_s, 1_000_000),
        output: plan::OutputControl { snapshot_interval_s: end_time_s, history_interval_s: end_time_s },
        artificial_viscosity: Some(plan::ArtificialViscosity { alpha: 1.0, beta: 1.0, eta_sq: 0.01, balsara: false }),
        artificial_stress: None,
        thermal: None,
        contact,
        wall: None,
    }
}

fn material_of(name: &str) -> Material {
    material(name, true)
}

/// A judged impact at `speed` with rebound distance `distance` and threshold 1 (synthetic: the
/// window code reads only speed, outcome and the two distances).
pub fn judged(speed: f64, distance: f64) -> coldspray::study::impact::ImpactResult {
    let energy = serde_json::to_value(coldspray::sph::diagnostics::Energy::default()).unwrap();
    serde_json::from_value(serde_json::json!({
        "speed_m_per_s": speed, "outcome": if distance > 1.0 { "rebounded" } else { "deposited" },
        "rebound_distance_m": distance, "rebound_distance_extrapolated": false, "rebound_threshold_m": 1.0,
        "contact_time_s": 0.0, "observed_at_s": 0.0, "stopped_early": false, "restitution": 0.0,
        "bonded_length_m": 0.0, "bonds": null, "flattening_ratio": 1.0, "height_ratio": 1.0,
        "crater_depth_m": 0.0, "interface_max_temperature_k": null, "interface_max_plastic_strain": 0.0,
        "energy": energy, "particles": 1, "steps": 1, "wall_time_s": 0.0
    }))
    .unwrap()
}
