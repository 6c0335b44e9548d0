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
    /// Write the value into a scene; `false` when its section is absent (the scene does not use
    /// the term). Integer fields truncate: [`set`] refuses a value that does not read back.
    pub set: fn(&mut Scene, f64) -> bool,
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
        set: |s, v| {
            s.particle.diameter_m = v;
            true
        },
    },
    Param {
        path: "particle.velocity_m_per_s",
        unit: "m/s",
        min: 0.0,
        max: 3000.0,
        description: "impact speed, towards the substrate",
        get: |s| Some(s.particle.velocity_m_per_s),
        set: |s, v| {
            s.particle.velocity_m_per_s = v;
            true
        },
    },
    Param {
        path: "particle.length_m",
        unit: "m",
        min: 1e-7,
        max: 1.0,
        description: "length of a bar-shaped particle along the impact direction",
        get: |s| s.particle.length_m,
        set: |s, v| {
            s.particle.length_m = Some(v);
            true
        },
    },
    Param {
        path: "particle.gap_spacings",
        unit: "lattice spacings",
        min: 0.0,
        max: 1000.0,
        description: "gap between particle and substrate surfaces (below 0 the bodies would overlap)",
        get: |s| Some(s.particle.gap_spacings),
        set: |s, v| {
            s.particle.gap_spacings = v;
            true
        },
    },
    Param {
        path: "particle.initial_temperature_k",
        unit: "K",
        min: 1.0,
        max: 5000.0,
        description: "initial particle temperature",
        get: |s| s.particle.initial_temperature_k,
        set: |s, v| {
            s.particle.initial_temperature_k = Some(v);
            true
        },
    },
    Param {
        path: "substrate.width_diameters",
        unit: "particle diameters",
        min: 1.0,
        max: 100.0,
        description: "substrate width",
        get: |s| s.substrate.as_ref().map(|b| b.width_diameters),
        set: |s, v| s.substrate.as_mut().map(|b| b.width_diameters = v).is_some(),
    },
    Param {
        path: "substrate.height_diameters",
        unit: "particle diameters",
        min: 0.01,
        max: 100.0,
        description: "substrate height",
        get: |s| s.substrate.as_ref().map(|b| b.height_diameters),
        set: |s, v| s.substrate.as_mut().map(|b| b.height_diameters = v).is_some(),
    },
    Param {
        path: "substrate.fixed_layers",
        unit: "rows",
        min: 0.0,
        max: 20.0,
        description: "rows of fixed particles at the substrate bottom",
        get: |s| s.substrate.as_ref().map(|b| b.fixed_layers as f64),
        set: |s, v| s.substrate.as_mut().map(|b| b.fixed_layers = v as u32).is_some(),
    },
    Param {
        path: "substrate.initial_temperature_k",
        unit: "K",
        min: 1.0,
        max: 5000.0,
        description: "initial substrate temperature",
        get: |s| s.substrate.as_ref().and_then(|b| b.initial_temperature_k),
        set: |s, v| s.substrate.as_mut().map(|b| b.initial_temperature_k = Some(v)).is_some(),
    },
    Param {
        path: "resolution.particles_per_diameter",
        unit: "cells",
        min: 4.0,
        max: 400.0,
        description: "lattice cells across the particle diameter",
        get: |s| Some(s.resolution.particles_per_diameter as f64),
        set: |s, v| {
            s.resolution.particles_per_diameter = v as u32;
            true
        },
    },
    Param {
        path: "resolution.smoothing_length_over_spacing",
        unit: "h/Δp",
        min: 1.0,
        max: 3.0,
        description: "smoothing length over lattice spacing (below 1 the kernel sees too few neighbours)",
        get: |s| Some(s.resolution.smoothing_length_over_spacing),
        set: |s, v| {
            s.resolution.smoothing_length_over_spacing = v;
            true
        },
    },
    Param {
        path: "time.end_time_s",
        unit: "s",
        min: 1e-12,
        max: 1e-3,
        description: "end time",
        get: |s| Some(s.time.end_time_s),
        set: |s, v| {
            s.time.end_time_s = v;
            true
        },
    },
    Param {
        path: "time.courant",
        unit: "1",
        min: 1e-3,
        max: 10.0,
        description: "Courant number C in Δt ≤ C h/(c + |v|) (above 1 a run will diverge)",
        get: |s| Some(s.time.courant),
        set: |s, v| {
            s.time.courant = v;
            true
        },
    },
    Param {
        path: "time.acceleration_factor",
        unit: "1",
        min: 1e-3,
        max: 10.0,
        description: "factor a in Δt ≤ a sqrt(h/|dv/dt|)",
        get: |s| Some(s.time.acceleration_factor),
        set: |s, v| {
            s.time.acceleration_factor = v;
            true
        },
    },
    Param {
        path: "time.max_steps",
        unit: "steps",
        min: 1.0,
        max: 1e9,
        description: "step limit",
        get: |s| Some(s.time.max_steps as f64),
        set: |s, v| {
            s.time.max_steps = v as u64;
            true
        },
    },
    Param {
        path: "time.max_energy_drift",
        unit: "of initial kinetic energy",
        min: 1e-9,
        max: 1e3,
        description: "energy drift at which a run stops with a diagnosis",
        get: |s| Some(s.time.max_energy_drift),
        set: |s, v| {
            s.time.max_energy_drift = v;
            true
        },
    },
    Param {
        path: "output.snapshot_interval_s",
        unit: "s",
        min: 1e-12,
        max: 1.0,
        description: "interval between VTK snapshots",
        get: |s| Some(s.output.snapshot_interval_s),
        set: |s, v| {
            s.output.snapshot_interval_s = v;
            true
        },
    },
    Param {
        path: "output.history_interval_s",
        unit: "s",
        min: 1e-12,
        max: 1.0,
        description: "interval between time-history rows",
        get: |s| Some(s.output.history_interval_s),
        set: |s, v| {
            s.output.history_interval_s = v;
            true
        },
    },
    Param {
        path: "artificial_viscosity.alpha",
        unit: "1",
        min: 0.0,
        max: 10.0,
        description: "linear artificial-viscosity coefficient α",
        get: |s| s.artificial_viscosity.as_ref().map(|a| a.alpha),
        set: |s, v| s.artificial_viscosity.as_mut().map(|a| a.alpha = v).is_some(),
    },
    Param {
        path: "artificial_viscosity.beta",
        unit: "1",
        min: 0.0,
        max: 10.0,
        description: "quadratic artificial-viscosity coefficient β",
        get: |s| s.artificial_viscosity.as_ref().map(|a| a.beta),
        set: |s, v| s.artificial_viscosity.as_mut().map(|a| a.beta = v).is_some(),
    },
    Param {
        path: "artificial_stress.epsilon",
        unit: "1",
        min: 0.0,
        max: 1.0,
        description: "artificial-stress fraction ε",
        get: |s| s.artificial_stress.as_ref().map(|a| a.epsilon),
        set: |s, v| s.artificial_stress.as_mut().map(|a| a.epsilon = v).is_some(),
    },
    Param {
        path: "artificial_stress.exponent",
        unit: "1",
        min: 1.0,
        max: 12.0,
        description: "artificial-stress exponent n",
        get: |s| s.artificial_stress.as_ref().map(|a| a.exponent as f64),
        set: |s, v| s.artificial_stress.as_mut().map(|a| a.exponent = v as i32).is_some(),
    },
    Param {
        path: "thermal.taylor_quinney",
        unit: "1",
        min: 0.0,
        max: 1.0,
        description: "Taylor–Quinney fraction β of plastic work turned into heat",
        get: |s| s.thermal.as_ref().map(|t| t.taylor_quinney),
        set: |s, v| s.thermal.as_mut().map(|t| t.taylor_quinney = v).is_some(),
    },
    Param {
        path: "contact.cohesive_zone.sigma0_pa",
        unit: "Pa",
        min: 1e3,
        max: 1e10,
        description: "cohesive traction σ0 of the Dugdale–Barenblatt zone (seed ~1e7)",
        get: |s| s.contact.cohesive_zone.as_ref().map(|c| c.sigma0_pa),
        set: |s, v| s.contact.cohesive_zone.as_mut().map(|c| c.sigma0_pa = v).is_some(),
    },
    Param {
        path: "contact.cohesive_zone.delta_c_m",
        unit: "m",
        min: 1e-12,
        max: 1e-4,
        description: "critical opening δc of the cohesive zone (seed ~1e-8)",
        get: |s| s.contact.cohesive_zone.as_ref().map(|c| c.delta_c_m),
        set: |s, v| s.contact.cohesive_zone.as_mut().map(|c| c.delta_c_m = v).is_some(),
    },
    Param {
        path: "contact.cohesive_zone.shear_ratio",
        unit: "1",
        min: 1e-3,
        max: 10.0,
        description: "mode-mixity weight β of the cohesive zone: shear strength β σ0, slip limit δc/β (default 1)",
        get: |s| s.contact.cohesive_zone.as_ref().map(|c| c.shear_ratio),
        set: |s, v| s.contact.cohesive_zone.as_mut().map(|c| c.shear_ratio = v).is_some(),
    },
    Param {
        path: "contact.cohesive_zone.activation.threshold",
        unit: "1, K, Pa or Pa s",
        min: 0.0,
        max: 1e12,
        description: "activation threshold m0 of the bonds (plastic strain 0-100, temperature 0-1e4 K, pressure 0-1e12 Pa, or pressure impulse 0-1e6 Pa s)",
        get: |s| s.contact.cohesive_zone.as_ref().and_then(|c| c.activation.as_ref()).map(|a| a.threshold),
        set: |s, v| {
            s.contact.cohesive_zone.as_mut().and_then(|c| c.activation.as_mut()).map(|a| a.threshold = v).is_some()
        },
    },
    Param {
        path: "contact.cohesive_zone.activation.ramp",
        unit: "1, K, Pa or Pa s",
        min: 1e-6,
        max: 1e12,
        description: "width of the activation ramp from no to full bond strength (measure's unit)",
        get: |s| s.contact.cohesive_zone.as_ref().and_then(|c| c.activation.as_ref()).map(|a| a.ramp),
        set: |s, v| s.contact.cohesive_zone.as_mut().and_then(|c| c.activation.as_mut()).map(|a| a.ramp = v).is_some(),
    },
    Param {
        path: "contact.cohesive_zone.activation.pressure_floor_pa",
        unit: "Pa",
        min: 0.0,
        max: 1e12,
        description: "impulse activations only (pressure_impulse, surface_impulse, contact_impulse): the pressure floor above which contact pressure or traction adds to the impulse (default 0)",
        get: |s| s.contact.cohesive_zone.as_ref().and_then(|c| c.activation.as_ref()).and_then(|a| a.pressure_floor_pa),
        set: |s, v| {
            s.contact
                .cohesive_zone
                .as_mut()
                .and_then(|c| c.activation.as_mut())
                .map(|a| a.pressure_floor_pa = Some(v))
                .is_some()
        },
    },
    Param {
        path: "contact.cohesive_zone.activation.average_radius_m",
        unit: "m",
        min: 1e-9,
        max: 1e-3,
        description: "plastic_strain, temperature and pressure activations only: radius of the layer (same body, smooth weight) over which each side's field is averaged before the bond reads it (default: the particle's own value)",
        get: |s| s.contact.cohesive_zone.as_ref().and_then(|c| c.activation.as_ref()).and_then(|a| a.average_radius_m),
        set: |s, v| {
            s.contact
                .cohesive_zone
                .as_mut()
                .and_then(|c| c.activation.as_mut())
                .map(|a| a.average_radius_m = Some(v))
                .is_some()
        },
    },
    Param {
        path: "deposition.separation_speed_m_per_s",
        unit: "m/s",
        min: 1e-3,
        max: 1e3,
        description: "separation judgement: normal speed of the attached piece above which it leaves (default 2)",
        get: |s| Some(s.deposition.separation_speed_m_per_s),
        set: |s, v| {
            s.deposition.separation_speed_m_per_s = v;
            true
        },
    },
    Param {
        path: "deposition.min_bonded_fraction",
        unit: "1",
        min: 0.0,
        max: 1.0,
        description: "separation judgement: smallest bonded fraction of the contact of a deposit (default 0.05)",
        get: |s| Some(s.deposition.min_bonded_fraction),
        set: |s, v| {
            s.deposition.min_bonded_fraction = v;
            true
        },
    },
    Param {
        path: "deposition.cap_factor",
        unit: "1",
        min: 1.0,
        max: 1e3,
        description: "separation judgement: decision cap in units of D/v + D/c_L + δc/v_s after contact (default 12)",
        get: |s| Some(s.deposition.cap_factor),
        set: |s, v| {
            s.deposition.cap_factor = v;
            true
        },
    },
    Param {
        path: "deposition.observe_after_contact_s",
        unit: "s",
        min: 1e-10,
        max: 1e-5,
        description: "time after first contact at which the rebound distance is taken",
        get: |s| Some(s.deposition.observe_after_contact_s),
        set: |s, v| {
            s.deposition.observe_after_contact_s = v;
            true
        },
    },
    Param {
        path: "deposition.rebound_threshold_spacings",
        unit: "1",
        min: 0.01,
        max: 100.0,
        description: "rebound distance above which a particle has rebounded, in lattice spacings",
        get: |s| Some(s.deposition.rebound_threshold_spacings),
        set: |s, v| {
            s.deposition.rebound_threshold_spacings = v;
            true
        },
    },
    Param {
        path: "window.from_m_per_s",
        unit: "m/s",
        min: 1.0,
        max: 1e4,
        description: "lowest speed of the window search (below window.to_m_per_s)",
        get: |s| Some(s.window.from_m_per_s),
        set: |s, v| {
            s.window.from_m_per_s = v;
            true
        },
    },
    Param {
        path: "window.to_m_per_s",
        unit: "m/s",
        min: 1.0,
        max: 1e4,
        description: "highest speed of the window search",
        get: |s| Some(s.window.to_m_per_s),
        set: |s, v| {
            s.window.to_m_per_s = v;
            true
        },
    },
    Param {
        path: "window.scan_points",
        unit: "1",
        min: 2.0,
        max: 200.0,
        description: "speeds of the window's bracketing scan",
        get: |s| Some(s.window.scan_points as f64),
        set: |s, v| {
            s.window.scan_points = v as u32;
            true
        },
    },
    Param {
        path: "window.tolerance_m_per_s",
        unit: "m/s",
        min: 0.01,
        max: 1e3,
        description: "half-width to which each window end is bisected",
        get: |s| Some(s.window.tolerance_m_per_s),
        set: |s, v| {
            s.window.tolerance_m_per_s = v;
            true
        },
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
        key: "mie_gruneisen.spall_strength_pa",
        unit: "Pa",
        min: 1e6,
        max: 1e11,
        description: "spall strength p_s: the pressure is cut off at −p_s (scene override only)",
    },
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
        "spall_strength_pa" => "mie_gruneisen.spall_strength_pa",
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
        let mut values: Vec<(&str, Option<f64>)> = vec![
            ("density_kg_per_m3", ov.density_kg_per_m3),
            ("shear_modulus_pa", ov.shear_modulus_pa),
            ("spall_strength_pa", ov.spall_strength_pa),
        ];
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

/// The material values a scene may override, as `materials.<name>.<key>` (key as in the scene).
const MATERIAL_OVERRIDES: [&str; 8] = [
    "density_kg_per_m3",
    "shear_modulus_pa",
    "spall_strength_pa",
    "johnson_cook.a_pa",
    "johnson_cook.b_pa",
    "johnson_cook.n",
    "johnson_cook.c",
    "johnson_cook.m",
];

/// Bounds `(min, max)` of the value at dotted `path` in `scene`, if it can be set there: a scene
/// value of [`PARAMS`] whose section the scene has, or a material override
/// (`materials.<name>.<key>`, see `MATERIAL_OVERRIDES`) of a material that a body uses. The error
/// says why not.
pub fn settable(scene: &Scene, path: &str) -> Result<(f64, f64), String> {
    if let Some(meta) = PARAMS.iter().find(|m| m.path == path) {
        if path.starts_with("substrate.") && scene.substrate.is_none() {
            return Err(format!("'{path}': this scene has a [wall], not a [substrate]"));
        }
        return match (meta.get)(scene) {
            Some(_) => Ok((meta.min, meta.max)),
            None if meta.path.ends_with("length_m") || meta.path.ends_with("initial_temperature_k") => {
                Ok((meta.min, meta.max))
            }
            None => Err(format!("'{path}' belongs to a term this scene does not use")),
        };
    }
    let Some(rest) = path.strip_prefix("materials.") else {
        return Err(format!("'{path}' is not a scene value that can be set (see `coldspray params`)"));
    };
    let (name, key) = rest.split_once('.').unwrap_or((rest, ""));
    if !scene.uses_material(name) {
        return Err(format!("no body uses material '{name}'"));
    }
    if !MATERIAL_OVERRIDES.contains(&key) {
        return Err(format!(
            "'{path}' is not a material value a scene can override; allowed: {}",
            MATERIAL_OVERRIDES.join(", ")
        ));
    }
    let meta = MATERIAL_PARAMS.iter().find(|m| m.key == override_key(key)).expect("every override is in the table");
    Ok((meta.min, meta.max))
}

/// Unit of the value at dotted `path` (a scene value of [`PARAMS`] or a material override
/// `materials.<name>.<key>`), as `coldspray params` lists it; `None` for a path neither names.
pub fn unit(path: &str) -> Option<&'static str> {
    if let Some(meta) = PARAMS.iter().find(|m| m.path == path) {
        return Some(meta.unit);
    }
    let key = path.strip_prefix("materials.")?.split_once('.')?.1;
    MATERIAL_PARAMS.iter().find(|m| m.key == override_key(key)).map(|m| m.unit)
}

/// Write `value` at dotted `path` into `scene`, through the same table that validates it: the
/// path must be [`settable`], the value inside its range and, for an integer field, an integer.
/// The scene as a whole is validated again when it is resolved.
pub fn set(scene: &mut Scene, path: &str, value: f64) -> Result<(), String> {
    let (min, max) = settable(scene, path)?;
    if !(value >= min && value <= max) {
        return Err(format!("{value} is out of range: '{path}' must lie in [{min:e}, {max:e}]"));
    }
    if let Some(meta) = PARAMS.iter().find(|m| m.path == path) {
        if !(meta.set)(scene, value) {
            return Err(format!("'{path}' belongs to a term this scene does not use"));
        }
        if (meta.get)(scene) != Some(value) {
            return Err(format!("{value} is not an integer: '{path}' takes whole numbers"));
        }
        return Ok(());
    }
    let rest = path.strip_prefix("materials.").expect("settable checked the prefix");
    let (name, key) = rest.split_once('.').expect("settable checked the key");
    let o = scene.materials.entry(name.to_string()).or_default();
    let slot = match key {
        "density_kg_per_m3" => &mut o.density_kg_per_m3,
        "shear_modulus_pa" => &mut o.shear_modulus_pa,
        "spall_strength_pa" => &mut o.spall_strength_pa,
        k => {
            let j = o.johnson_cook.get_or_insert_with(Default::default);
            match k {
                "johnson_cook.a_pa" => &mut j.a_pa,
                "johnson_cook.b_pa" => &mut j.b_pa,
                "johnson_cook.n" => &mut j.n,
                "johnson_cook.c" => &mut j.c,
                _ => &mut j.m,
            }
        }
    };
    *slot = Some(value);
    Ok(())
}
