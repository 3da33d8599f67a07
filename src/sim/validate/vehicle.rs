//! Validation of a follower's vehicle: its model's parameters (ranges, buoyancy, the full `M_A`) and
//! its ocean current, compiled into the plant the simulation steps. Moved out of `validate.rs` as is.

use super::super::models::{Auv, DoubleIntegrator, Model, TwoLinkArm};
use super::super::scenario::ModelSpec;
use super::{MAX_MAGNITUDE, MIN_POSITIVE, Report, positive_in_range};

/// Every number in a parameter struct (via serde) with |x| > [`MAX_MAGNITUDE`] or 0 < |x| < [`MIN_POSITIVE`]: `(name, value)`.
fn params_out_of_range<T: serde::Serialize>(params: &T) -> Vec<(String, f64)> {
    let Ok(serde_json::Value::Object(map)) = serde_json::to_value(params) else {
        return Vec::new();
    };
    map.into_iter()
        .filter_map(|(k, v)| v.as_f64().map(|x| (k, x)))
        .filter(|(_, x)| x.abs() > MAX_MAGNITUDE || (*x != 0.0 && x.abs() < MIN_POSITIVE))
        .collect()
}

pub(super) fn compile_model(
    r: &mut Report,
    field: &str,
    spec: &ModelSpec,
    m: usize,
) -> Option<Model> {
    let bad_params = |r: &mut Report, fields: Vec<&'static str>| {
        for name in &fields {
            r.error(
                format!("{field}.params.{name}"),
                "must be finite and positive (friction and gravity: non-negative)",
                "use a physical value or leave the field out for the default",
            );
        }
        fields.is_empty()
    };
    match spec {
        ModelSpec::DoubleIntegrator { mass } => {
            if !positive_in_range(*mass) {
                r.error(
                    format!("{field}.mass"),
                    format!(
                        "is {mass}; a mass must be positive, between {MIN_POSITIVE:e} and {MAX_MAGNITUDE:e} kg"
                    ),
                    "use a positive mass in kg",
                );
                return None;
            }
            Some(Model::DoubleIntegrator(DoubleIntegrator {
                dim: m,
                mass: *mass,
            }))
        }
        ModelSpec::TwoLinkArm { params } => {
            if m != 2 {
                r.error(
                    format!("{field}.kind"),
                    format!("a two-link arm has 2 joints but the scenario's dim is {m}"),
                    "set dim = 2, or use kind = \"double_integrator\"",
                );
                return None;
            }
            (bad_params(r, params.invalid_fields()) && params_in_range(r, field, params))
                .then(|| Model::TwoLinkArm(TwoLinkArm::new(params.clone())))
        }
        ModelSpec::Auv { params } => {
            if m != 6 {
                r.error(
                    format!("{field}.kind"),
                    format!("the AUV has 6 degrees of freedom but the scenario's dim is {m}"),
                    "set dim = 6, or use kind = \"double_integrator\"",
                );
                return None;
            }
            if !(bad_params(r, params.invalid_fields()) && params_in_range(r, field, params)) {
                return None;
            }
            let water = params.water_issues();
            for (name, message, fix) in &water {
                r.error(format!("{field}.params.{name}"), message, fix);
            }
            if !water.is_empty() {
                return None;
            }
            match Auv::new(params.clone()) {
                Ok(a) => Some(Model::Auv(a)),
                Err(e) => {
                    r.error(
                        format!("{field}.params"),
                        format!("{e}"),
                        "check the masses, inertias and added masses",
                    );
                    None
                }
            }
        }
    }
}

/// An ocean current's issues, reported at `field`.
pub(super) fn check_current(r: &mut Report, field: &str, c: &super::super::current::CurrentSpec) {
    for (suffix, message, fix) in c.issues() {
        r.error(format!("{field}.{suffix}"), message, fix);
    }
}

/// Model parameters of magnitude within [`MIN_POSITIVE`]..=[`MAX_MAGNITUDE`] (or exactly 0).
fn params_in_range<T: serde::Serialize>(r: &mut Report, field: &str, params: &T) -> bool {
    let bad = params_out_of_range(params);
    for (name, x) in &bad {
        r.error(
            format!("{field}.params.{name}"),
            format!(
                "is {x:e}; model parameters must be 0 or of magnitude {MIN_POSITIVE:e} to {MAX_MAGNITUDE:e}"
            ),
            "use a physical value or leave the field out for the default",
        );
    }
    bad.is_empty()
}
