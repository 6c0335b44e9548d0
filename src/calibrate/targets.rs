//! Calibration targets: what each measures (a registry observable of the state, a rebound
//! distance, a window end, a profile distance) and its value, resolved from the study's
//! checked `[calibration]` section against the observable registry and the reference data.

use super::{CalibrationError, section};
use crate::scene::Study;
use crate::study::observables;
use crate::study::profile;
use crate::study::reference;
use serde::Serialize;

/// What a target measures: an observable of the state a stated time after contact (any entry of
/// `study::observables::REGISTRY`, by name), the rebound distance of a judged impact, a window
/// end, or the distance to a profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Observable {
    State(&'static observables::Observable),
    ReboundDistanceM,
    VCrMPerS,
    VMaxMPerS,
    ProfileMeanDistanceOverD,
}

impl Serialize for Observable {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl Observable {
    /// The targets that are not state observables.
    const OTHERS: [(&'static str, Observable); 4] = [
        ("rebound_distance_m", Observable::ReboundDistanceM),
        ("v_cr_m_per_s", Observable::VCrMPerS),
        ("v_max_m_per_s", Observable::VMaxMPerS),
        ("profile_mean_distance_over_d", Observable::ProfileMeanDistanceOverD),
    ];
    /// The observable a study names, if any.
    fn named(name: &str) -> Option<Observable> {
        observables::named(name)
            .map(Observable::State)
            .or_else(|| Observable::OTHERS.iter().find(|(n, _)| *n == name).map(|(_, o)| *o))
    }
    /// Its name in a study file.
    pub fn name(self) -> &'static str {
        match self {
            Observable::State(o) => o.name,
            other => Observable::OTHERS.iter().find(|(_, o)| *o == other).expect("listed").0,
        }
    }
    fn is_shape(self) -> bool {
        matches!(self, Observable::State(_))
    }
    pub(super) fn is_window_end(self) -> bool {
        matches!(self, Observable::VCrMPerS | Observable::VMaxMPerS)
    }
}

/// A target, resolved: its value read from the reference data where the study names a source.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Target {
    pub observable: Observable,
    /// Impact speed (m/s) of shape and rebound targets.
    pub speed_m_per_s: Option<f64>,
    /// Time after contact of shape targets (s).
    pub after_contact_s: Option<f64>,
    /// Target value in the observable's unit (0 for a profile: coincidence).
    pub value: f64,
    pub weight: f64,
    pub source: String,
    /// The profile of a profile target, loaded and validated.
    pub profile: Option<profile::Profile>,
}

/// Resolve the targets of the `[calibration]` section (values named by `reference` are read
/// from `data_dir/published_windows.csv`).
pub fn targets(study: &Study) -> Result<Vec<Target>, CalibrationError> {
    let cal = section(study)?;
    let (path, data_dir) = (&study.path, &study.data_dir);
    let names =
        format!("{}, or a state observable: {}", Observable::OTHERS.map(|(n, _)| n).join(", "), observables::names());
    let mut out = Vec::new();
    for (k, t) in cal.targets.iter().enumerate() {
        let field = format!("calibration.targets[{k}]");
        let bad = |what: String| CalibrationError::Invalid(format!("{}: field `{field}{what}", path.display()));
        let Some(observable) = Observable::named(&t.observable) else {
            return Err(bad(format!(".observable`: '{}'; allowed {names}", t.observable)));
        };
        let profile = match (&t.profile, observable) {
            (Some(file), Observable::ProfileMeanDistanceOverD) => Some(profile::load(file)?),
            (None, Observable::ProfileMeanDistanceOverD) => {
                return Err(bad(".profile`: a profile target needs its profile file".into()));
            }
            (Some(_), _) => return Err(bad(".profile`: only profile targets take a profile file".into())),
            (None, _) => None,
        };
        let value = match (&t.value, &t.reference) {
            (None, None) if profile.is_some() => 0.0,
            (Some(v), None) if profile.is_none() => *v,
            (None, Some(source)) if observable.is_window_end() => {
                let windows = reference::published_windows(data_dir)?;
                let allowed: Vec<&str> = windows.iter().map(|w| w.source.as_str()).collect();
                let w = windows
                    .iter()
                    .find(|w| &w.source == source)
                    .ok_or_else(|| bad(format!(".reference`: '{source}'; allowed {}", allowed.join(", "))))?;
                if observable == Observable::VCrMPerS { w.v_cr_m_per_s } else { w.v_max_m_per_s }
            }
            (None, Some(_)) => return Err(bad("`: `reference` is offered for window ends only".into())),
            _ if profile.is_some() => return Err(bad("`: a profile target takes no `value` or `reference`".into())),
            _ => return Err(bad("`: give exactly one of `value` and `reference`".into())),
        };
        let speed = t.speed_m_per_s;
        let after = t.after_contact_s;
        let shape_ok = !observable.is_shape() || after.is_some_and(|a| a > 0.0);
        let speed_ok = if observable.is_window_end() { speed.is_none() } else { speed.is_some_and(|v| v > 0.0) };
        let after_ok = observable.is_shape() || after.is_none();
        if !(shape_ok && speed_ok && after_ok) {
            return Err(bad(
                "`: state targets need speed_m_per_s > 0 and after_contact_s > 0; rebound targets need speed_m_per_s > 0 only; window ends take neither".into(),
            ));
        }
        if !((value > 0.0 || profile.is_some()) && t.weight >= 0.0) {
            return Err(bad("`: the value must be > 0 and the weight ≥ 0".into()));
        }
        out.push(Target {
            observable,
            speed_m_per_s: speed,
            after_contact_s: after,
            value,
            weight: t.weight,
            source: t.source.clone(),
            profile,
        });
    }
    Ok(out)
}
