//! Parameter metadata: name, unit, allowed range and description of every numeric scene value, in
//! one table. Scene validation reads it; so do `coldspray params` (the CLI's reference) and, later,
//! the calibration parameter space. A value outside its range is an error that names the file,
//! the field and the range.

use super::SceneError;
use super::raw::Scene;
use std::path::Path;

/// Metadata of one numeric scene value.
pub struct Param {
    /// Dotted path in the scene file (also the `--set` path).
    pub path: &'static str,
    pub unit: &'static str,
    /// Inclusive lower bound.
    pub min: f64,
    /// Inclusive upper bound.
    pub max: f64,
    pub description: &'static str,
    /// Read the value from a scene (`None` when the section or optional field is absent).
    pub get: fn(&Scene) -> Option<f64>,
}

/// Every numeric value of a scene.
pub static PARAMS: &[Param] = &[
    Param {
        path: "particle.diameter_m",
        unit: "m",
        min: 1e-7,
        max: 0.1,
        description: "particle diameter D (a bar's width)",
        get: |s| Some(s.particle.diameter_m),
    },
    Param {
        path: "particle.velocity_m_per_s",
        unit: "m/s",
        min: 0.0,
        max: 3000.0,
        description: "impact speed, towards the substrate",
        get: |s| Some(s.particle.velocity_m_per_s),
    },
    Param {
        path: "particle.length_m",
        unit: "m",
        min: 1e-7,
        max: 1.0,
        description: "length of a bar-shaped particle along the impact direction",
        get: |s| s.particle.length_m,
    },
    Param {
        path: "particle.gap_spacings",
        unit: "lattice spacings",
        min: 0.0,
        max: 1000.0,
        description: "gap between particle and substrate surfaces (below 0 the bodies would overlap)",
        get: |s| Some(s.particle.gap_spacings),
    },
    Param {
        path: "particle.initial_temperature_k",
        unit: "K",
        min: 1.0,
        max: 5000.0,
        description: "initial particle temperature",
        get: |s| s.particle.initial_temperature_k,
    },
    Param {
        path: "substrate.width_diameters",
        unit: "particle diameters",
        min: 1.0,
        max: 100.0,
        description: "substrate width",
        get: |s| Some(s.substrate.width_diameters),
    },
    Param {
        path: "substrate.height_diameters",
        unit: "particle diameters",
        min: 0.01,
        max: 100.0,
        description: "substrate height",
        get: |s| Some(s.substrate.height_diameters),
    },
    Param {
        path: "substrate.fixed_layers",
        unit: "rows",
        min: 0.0,
        max: 20.0,
        description: "rows of fixed particles at the substrate bottom",
        get: |s| Some(s.substrate.fixed_layers as f64),
    },
    Param {
        path: "substrate.initial_temperature_k",
        unit: "K",
        min: 1.0,
        max: 5000.0,
        description: "initial substrate temperature",
        get: |s| s.substrate.initial_temperature_k,
    },
    Param {
        path: "resolution.particles_per_diameter",
        unit: "cells",
        min: 4.0,
        max: 400.0,
        description: "lattice cells across the particle diameter",
        get: |s| Some(s.resolution.particles_per_diameter as f64),
    },
    Param {
        path: "resolution.smoothing_length_over_spacing",
        unit: "h/Δp",
        min: 1.0,
        max: 3.0,
        description: "smoothing length over lattice spacing (below 1 the kernel sees too few neighbours)",
        get: |s| Some(s.resolution.smoothing_length_over_spacing),
    },
    Param {
        path: "time.end_time_s",
        unit: "s",
        min: 1e-12,
        max: 1e-3,
        description: "end time",
        get: |s| Some(s.time.end_time_s),
    },
    Param {
        path: "time.courant",
        unit: "1",
        min: 1e-3,
        max: 10.0,
        description: "Courant number C in Δt ≤ C h/(c + |v|) (above 1 a run will diverge)",
        get: |s| Some(s.time.courant),
    },
    Param {
        path: "time.acceleration_factor",
        unit: "1",
        min: 1e-3,
        max: 10.0,
        description: "factor a in Δt ≤ a sqrt(h/|dv/dt|)",
        get: |s| Some(s.time.acceleration_factor),
    },
    Param {
        path: "time.max_steps",
        unit: "steps",
        min: 1.0,
        max: 1e9,
        description: "step limit",
        get: |s| Some(s.time.max_steps as f64),
    },
    Param {
        path: "time.max_energy_drift",
        unit: "of initial kinetic energy",
        min: 1e-9,
        max: 1e3,
        description: "energy drift at which a run stops with a diagnosis",
        get: |s| Some(s.time.max_energy_drift),
    },
    Param {
        path: "output.snapshot_interval_s",
        unit: "s",
        min: 1e-12,
        max: 1.0,
        description: "interval between VTK snapshots",
        get: |s| Some(s.output.snapshot_interval_s),
    },
    Param {
        path: "output.history_interval_s",
        unit: "s",
        min: 1e-12,
        max: 1.0,
        description: "interval between time-history rows",
        get: |s| Some(s.output.history_interval_s),
    },
    Param {
        path: "artificial_viscosity.alpha",
        unit: "1",
        min: 0.0,
        max: 10.0,
        description: "linear artificial-viscosity coefficient α",
        get: |s| s.artificial_viscosity.as_ref().map(|a| a.alpha),
    },
    Param {
        path: "artificial_viscosity.beta",
        unit: "1",
        min: 0.0,
        max: 10.0,
        description: "quadratic artificial-viscosity coefficient β",
        get: |s| s.artificial_viscosity.as_ref().map(|a| a.beta),
    },
    Param {
        path: "artificial_stress.epsilon",
        unit: "1",
        min: 0.0,
        max: 1.0,
        description: "artificial-stress fraction ε",
        get: |s| s.artificial_stress.as_ref().map(|a| a.epsilon),
    },
    Param {
        path: "artificial_stress.exponent",
        unit: "1",
        min: 1.0,
        max: 12.0,
        description: "artificial-stress exponent n",
        get: |s| s.artificial_stress.as_ref().map(|a| a.exponent as f64),
    },
    Param {
        path: "thermal.taylor_quinney",
        unit: "1",
        min: 0.0,
        max: 1.0,
        description: "Taylor–Quinney fraction β of plastic work turned into heat",
        get: |s| s.thermal.as_ref().map(|t| t.taylor_quinney),
    },
    Param {
        path: "contact.cohesive_zone.sigma0_pa",
        unit: "Pa",
        min: 1e3,
        max: 1e10,
        description: "cohesive traction σ0 of the Dugdale–Barenblatt zone (seed ~1e7)",
        get: |s| s.contact.cohesive_zone.as_ref().map(|c| c.sigma0_pa),
    },
    Param {
        path: "contact.cohesive_zone.delta_c_m",
        unit: "m",
        min: 1e-12,
        max: 1e-4,
        description: "critical opening δc of the cohesive zone (seed ~1e-8)",
        get: |s| s.contact.cohesive_zone.as_ref().map(|c| c.delta_c_m),
    },
    Param {
        path: "contact.cohesive_zone.shear_ratio",
        unit: "1",
        min: 1e-3,
        max: 10.0,
        description: "mode-mixity weight β of the cohesive zone: shear strength β σ0, slip limit δc/β (default 1)",
        get: |s| s.contact.cohesive_zone.as_ref().map(|c| c.shear_ratio),
    },
    Param {
        path: "deposition.observe_after_contact_s",
        unit: "s",
        min: 1e-10,
        max: 1e-5,
        description: "time after first contact at which the rebound distance is taken",
        get: |s| Some(s.deposition.observe_after_contact_s),
    },
    Param {
        path: "deposition.rebound_threshold_spacings",
        unit: "1",
        min: 0.01,
        max: 100.0,
        description: "rebound distance above which a particle has rebounded, in lattice spacings",
        get: |s| Some(s.deposition.rebound_threshold_spacings),
    },
    Param {
        path: "window.from_m_per_s",
        unit: "m/s",
        min: 1.0,
        max: 1e4,
        description: "lowest speed of the window search (below window.to_m_per_s)",
        get: |s| Some(s.window.from_m_per_s),
    },
    Param {
        path: "window.to_m_per_s",
        unit: "m/s",
        min: 1.0,
        max: 1e4,
        description: "highest speed of the window search",
        get: |s| Some(s.window.to_m_per_s),
    },
    Param {
        path: "window.scan_points",
        unit: "1",
        min: 2.0,
        max: 200.0,
        description: "speeds of the window's bracketing scan",
        get: |s| Some(s.window.scan_points as f64),
    },
    Param {
        path: "window.tolerance_m_per_s",
        unit: "m/s",
        min: 0.01,
        max: 1e3,
        description: "half-width to which each window end is bisected",
        get: |s| Some(s.window.tolerance_m_per_s),
    },
];

/// Metadata of a material value (path relative to `materials.<name>.` in a scene, or the key in a
/// material file).
pub struct MaterialParam {
    pub key: &'static str,
    pub unit: &'static str,
    pub min: f64,
    pub max: f64,
    pub description: &'static str,
}

/// Every material value, in files and scene overrides.
pub static MATERIAL_PARAMS: &[MaterialParam] = &[
    MaterialParam { key: "elastic.shear_modulus_pa", unit: "Pa", min: 1e6, max: 1e12, description: "shear modulus G" },
    MaterialParam {
        key: "mie_gruneisen.density_kg_per_m3",
        unit: "kg/m³",
        min: 1.0,
        max: 1e5,
        description: "reference density ρ0",
    },
    MaterialParam {
        key: "mie_gruneisen.c0_m_per_s",
        unit: "m/s",
        min: 10.0,
        max: 2e4,
        description: "bulk sound speed c0",
    },
    MaterialParam { key: "mie_gruneisen.s", unit: "1", min: 0.0, max: 5.0, description: "Us–Up slope s" },
    MaterialParam {
        key: "mie_gruneisen.gamma0", unit: "1", min: 0.0, max: 5.0, description: "Grüneisen parameter Γ0"
    },
    MaterialParam {
        key: "johnson_cook.a_pa",
        unit: "Pa",
        min: 0.0,
        max: 1e10,
        description: "Johnson–Cook initial yield stress A",
    },
    MaterialParam {
        key: "johnson_cook.b_pa",
        unit: "Pa",
        min: 0.0,
        max: 1e10,
        description: "Johnson–Cook hardening modulus B",
    },
    MaterialParam {
        key: "johnson_cook.n",
        unit: "1",
        min: 0.0,
        max: 2.0,
        description: "Johnson–Cook hardening exponent n",
    },
    MaterialParam {
        key: "johnson_cook.c",
        unit: "1",
        min: 0.0,
        max: 1.0,
        description: "Johnson–Cook strain-rate coefficient C",
    },
    MaterialParam {
        key: "johnson_cook.m",
        unit: "1",
        min: 0.01,
        max: 10.0,
        description: "Johnson–Cook thermal-softening exponent m",
    },
    MaterialParam {
        key: "johnson_cook.reference_strain_rate_per_s",
        unit: "1/s",
        min: 1e-9,
        max: 1e9,
        description: "Johnson–Cook reference strain rate ε̇0",
    },
    MaterialParam {
        key: "johnson_cook.reference_temperature_k",
        unit: "K",
        min: 1.0,
        max: 2000.0,
        description: "Johnson–Cook reference temperature T_ref",
    },
    MaterialParam {
        key: "thermal.specific_heat_j_per_kg_k",
        unit: "J/(kg K)",
        min: 1.0,
        max: 1e5,
        description: "specific heat c_p",
    },
    MaterialParam {
        key: "thermal.conductivity_w_per_m_k",
        unit: "W/(m K)",
        min: 0.0,
        max: 1e4,
        description: "thermal conductivity k",
    },
    MaterialParam {
        key: "thermal.melting_temperature_k",
        unit: "K",
        min: 1.0,
        max: 6000.0,
        description: "melting temperature T_m",
    },
];

/// Where a scene override key maps in the material table.
fn override_key(key: &str) -> &str {
    match key {
        "density_kg_per_m3" => "mie_gruneisen.density_kg_per_m3",
        "shear_modulus_pa" => "elastic.shear_modulus_pa",
        other => other,
    }
}

fn range_error(path: &Path, field: &str, value: f64, unit: &str, min: f64, max: f64, description: &str) -> SceneError {
    SceneError::Invalid {
        path: path.to_path_buf(),
        field: field.to_string(),
        message: format!("{value} is out of range: {description} must lie in [{min:e}, {max:e}] {unit}"),
    }
}

/// Check one material value (key as in a material file).
pub fn check_material_value(path: &Path, key: &str, value: f64) -> Result<(), SceneError> {
    let meta = MATERIAL_PARAMS.iter().find(|p| p.key == override_key(key));
    match meta {
        Some(p) if !(value >= p.min && value <= p.max) => {
            Err(range_error(path, key, value, p.unit, p.min, p.max, p.description))
        }
        _ => Ok(()),
    }
}

/// Check every numeric value of a scene against its range.
pub fn check_scene(path: &Path, scene: &Scene) -> Result<(), SceneError> {
    for p in PARAMS {
        if let Some(v) = (p.get)(scene)
            && !(v >= p.min && v <= p.max)
        {
            return Err(range_error(path, p.path, v, p.unit, p.min, p.max, p.description));
        }
    }
    for (name, ov) in &scene.materials {
        let mut values: Vec<(&str, Option<f64>)> =
            vec![("density_kg_per_m3", ov.density_kg_per_m3), ("shear_modulus_pa", ov.shear_modulus_pa)];
        if let Some(jc) = &ov.johnson_cook {
            values.extend([
                ("johnson_cook.a_pa", jc.a_pa),
                ("johnson_cook.b_pa", jc.b_pa),
                ("johnson_cook.n", jc.n),
                ("johnson_cook.c", jc.c),
                ("johnson_cook.m", jc.m),
            ]);
        }
        for (key, v) in values {
            if let Some(v) = v {
                check_material_value(path, key, v).map_err(|e| match e {
                    SceneError::Invalid { path, message, .. } => {
                        SceneError::Invalid { path, field: format!("materials.{name}.{key}"), message }
                    }
                    other => other,
                })?;
            }
        }
    }
    Ok(())
}
