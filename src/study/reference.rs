//! Reference data from `reference-data/`: published windows, the inputs of the empirical
//! correlations, and the A−R reconstruction built from the materials. Every loader names the file
//! and field it rejects.

use crate::analytic::{ar_model, critical_velocity};
use crate::scene::{SceneError, materials};
use crate::sph::material::{Material, Strength};
use polars::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One published deposition window.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PublishedWindow {
    pub source: String,
    pub method: String,
    pub v_cr_m_per_s: f64,
    pub v_max_m_per_s: f64,
    pub citation: String,
}

fn invalid(path: &Path, field: &str, message: impl Into<String>) -> SceneError {
    SceneError::Invalid { path: path.to_path_buf(), field: field.to_string(), message: message.into() }
}

/// Read `published_windows.csv` (through polars).
pub fn published_windows(data_dir: &Path) -> Result<Vec<PublishedWindow>, SceneError> {
    let path = data_dir.join("published_windows.csv");
    let df = CsvReadOptions::default()
        .with_has_header(true)
        .try_into_reader_with_file_path(Some(path.clone()))
        .and_then(|r| r.finish())
        .map_err(|e| SceneError::Parse { path: path.clone(), message: e.to_string() })?;
    let text = |name: &str| -> Result<Vec<String>, SceneError> {
        let col = df.column(name).map_err(|_| invalid(&path, name, "missing column"))?;
        let s = col.str().map_err(|_| invalid(&path, name, "expected text"))?;
        Ok(s.iter().map(|v| v.unwrap_or_default().to_string()).collect())
    };
    let number = |name: &str| -> Result<Vec<f64>, SceneError> {
        let col = df.column(name).map_err(|_| invalid(&path, name, "missing column"))?;
        let c = col.cast(&DataType::Float64).map_err(|_| invalid(&path, name, "expected numbers"))?;
        let f = c.f64().map_err(|_| invalid(&path, name, "expected numbers"))?;
        f.iter().map(|v| v.ok_or_else(|| invalid(&path, name, "empty cell"))).collect()
    };
    let (source, method, citation) = (text("source")?, text("method")?, text("citation")?);
    let (lo, hi) = (number("v_cr_m_per_s")?, number("v_max_m_per_s")?);
    let mut out = Vec::new();
    for k in 0..source.len() {
        if !(lo[k] > 0.0 && hi[k] > lo[k]) {
            return Err(invalid(&path, "v_cr_m_per_s", format!("row {}: need 0 < v_cr < v_max", k + 1)));
        }
        out.push(PublishedWindow {
            source: source[k].clone(),
            method: method[k].clone(),
            v_cr_m_per_s: lo[k],
            v_max_m_per_s: hi[k],
            citation: citation[k].clone(),
        });
    }
    Ok(out)
}

/// Young's modulus and Poisson's ratio from K = ρ0 c0² and G.
pub fn young_poisson(m: &Material) -> (f64, f64) {
    let (k, g) = (m.bulk_modulus(), m.shear_modulus());
    (9.0 * k * g / (3.0 * k + g), (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g)))
}

/// Inputs of the A−R model for a particle of `diameter_m` on a substrate: dynamic pressure 3 A
/// (Johnson–Cook initial yield; Johnson 1985 §6.3) and the effective modulus of the pair.
pub fn ar_inputs(particle: &Material, substrate: &Material, diameter_m: f64) -> ar_model::Inputs {
    let yield_pa = match &particle.strength {
        Strength::JohnsonCook(jc) => jc.a_pa,
        Strength::Elastic { .. } => f64::INFINITY,
    };
    let (e1, nu1) = young_poisson(particle);
    let (e2, nu2) = young_poisson(substrate);
    ar_model::Inputs {
        diameter_m,
        density_kg_per_m3: particle.reference_density(),
        dynamic_pressure_pa: 3.0 * yield_pa,
        effective_modulus_pa: 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2),
    }
}

#[derive(Deserialize)]
struct TaggedValue {
    value: f64,
    #[allow(dead_code)]
    tag: String,
    #[allow(dead_code)]
    #[serde(default)]
    note: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CriticalInputs {
    tensile_strength_pa: TaggedValue,
    impact_temperature_k: TaggedValue,
}

#[derive(Deserialize)]
struct CriticalFile {
    #[allow(dead_code)]
    correlations: toml::Table,
    materials: BTreeMap<String, CriticalInputs>,
}

/// Empirical critical velocities of one material.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct EmpiricalCritical {
    pub material: String,
    pub assadi_2003_m_per_s: f64,
    pub schmidt_2006_m_per_s: f64,
    pub inputs: critical_velocity::Inputs,
}

/// Evaluate the empirical correlations for `material` with inputs from `critical_velocity.toml`.
pub fn empirical_critical(data_dir: &Path, material: &str) -> Result<EmpiricalCritical, SceneError> {
    let path: PathBuf = data_dir.join("critical_velocity.toml");
    let text =
        std::fs::read_to_string(&path).map_err(|e| SceneError::Io { path: path.clone(), message: e.to_string() })?;
    let file: CriticalFile =
        toml::from_str(&text).map_err(|e| SceneError::Parse { path: path.clone(), message: e.to_string() })?;
    let own = file
        .materials
        .get(material)
        .ok_or_else(|| invalid(&path, &format!("materials.{material}"), "no correlation inputs for this material"))?;
    let m = materials::resolve(data_dir, material, None, &path, &format!("materials.{material}"))?;
    let inputs = critical_velocity::Inputs {
        density_kg_per_m3: m.reference_density(),
        melting_temperature_k: m.thermal.melting_temperature_k,
        tensile_strength_pa: own.tensile_strength_pa.value,
        specific_heat_j_per_kg_k: m.thermal.specific_heat_j_per_kg_k,
        impact_temperature_k: own.impact_temperature_k.value,
    };
    Ok(EmpiricalCritical {
        material: material.to_string(),
        assadi_2003_m_per_s: critical_velocity::assadi_2003(&inputs),
        schmidt_2006_m_per_s: critical_velocity::schmidt_2006(&inputs),
        inputs,
    })
}

/// One code's result for the axisymmetric 42CrMo4 Taylor bar (`taylor_42crmo4.toml`).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct TaylorResult {
    /// `dynela` or `abaqus`.
    pub code: String,
    pub final_length_m: f64,
    pub impact_face_diameter_m: f64,
    pub face_centre_plastic_strain: f64,
    /// Converted from the source's °C (K = °C + 273.15).
    pub face_centre_temperature_k: f64,
}

/// The published results of the 42CrMo4 Taylor bar, with the citation.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct TaylorReference {
    pub citation: String,
    pub results: Vec<TaylorResult>,
}

/// Read `taylor_42crmo4.toml`.
pub fn taylor_42crmo4(data_dir: &Path) -> Result<TaylorReference, SceneError> {
    let path = data_dir.join("taylor_42crmo4.toml");
    let text =
        std::fs::read_to_string(&path).map_err(|e| SceneError::Parse { path: path.clone(), message: e.to_string() })?;
    let t: toml::Table =
        toml::from_str(&text).map_err(|e| SceneError::Parse { path: path.clone(), message: e.to_string() })?;
    let citation = t
        .get("source")
        .and_then(|s| s.get("citation"))
        .and_then(|c| c.as_str())
        .ok_or_else(|| invalid(&path, "source.citation", "missing"))?
        .to_string();
    let results = t.get("results").and_then(|r| r.as_table()).ok_or_else(|| invalid(&path, "results", "missing"))?;
    let mut out = Vec::new();
    for (code, r) in results {
        let value = |field: &str| -> Result<f64, SceneError> {
            let v = r
                .get(field)
                .and_then(|f| f.get("value"))
                .and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)));
            v.filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| invalid(&path, &format!("results.{code}.{field}"), "missing or not a positive number"))
        };
        out.push(TaylorResult {
            code: code.clone(),
            final_length_m: value("final_length_m")?,
            impact_face_diameter_m: value("impact_face_diameter_m")?,
            face_centre_plastic_strain: value("face_centre_plastic_strain")?,
            face_centre_temperature_k: value("face_centre_temperature_c")? + 273.15,
        });
    }
    Ok(TaylorReference { citation, results: out })
}
