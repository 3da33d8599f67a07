//! The Vehicle panel's draft: the text fields being typed for a follower's plant, current and
//! actuator, and how a draft becomes a scenario (every number parsed, the field named when it is
//! not one), before `Run::new` validates it as the CLI does.

use super::Target;
use crate::sim::Scenario;
use crate::sim::actuator::ActuatorSpec;
use crate::sim::current::CurrentSpec;
use crate::sim::models::AuvParams;
use crate::sim::scenario::{FollowerSpec, ModelSpec};

/// What the user is typing: one text per number.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Draft {
    /// The follower the draft was read from.
    pub(super) source: usize,
    pub(super) model: ModelDraft,
    pub(super) current_on: bool,
    pub(super) current: [String; 3],
    /// Slow sinusoids of the current, kept as they are (not edited here).
    pub(super) current_terms: Vec<crate::sim::leaders::SineTerm>,
    pub(super) actuator_on: bool,
    pub(super) tau_max: Vec<String>,
    pub(super) rate_max: Vec<String>,
    pub(super) lag_secs: String,
}

#[derive(Clone, Debug, PartialEq)]
pub(super) enum ModelDraft {
    Auv(Box<AuvDraft>),
    DoubleIntegrator {
        mass: String,
    },
    /// Shown, not edited.
    TwoLink(crate::sim::models::TwoLinkParams),
}

#[derive(Clone, Debug, PartialEq)]
pub(super) struct AuvDraft {
    pub(super) mass: String,
    pub(super) gravity: String,
    /// Empty: B = W (neutral).
    pub(super) buoyancy: String,
    pub(super) inertia: [String; 3],
    pub(super) r_g: [String; 3],
    pub(super) r_b: [String; 3],
    pub(super) full_added_mass: bool,
    pub(super) added_mass: [String; 6],
    pub(super) added_mass_matrix: [[String; 6]; 6],
    pub(super) linear_damping: [String; 6],
    pub(super) quadratic_drag: [String; 6],
    pub(super) munk_moments: bool,
}

/// A number as typed back exactly (Rust's shortest round-trip form), so an untouched field
/// applies the value it showed.
pub(super) fn text(x: f64) -> String {
    format!("{x}")
}

pub(super) fn texts<const N: usize>(v: &[f64; N]) -> [String; N] {
    v.map(text)
}

impl AuvDraft {
    pub(super) fn new(p: &AuvParams) -> Self {
        let m_a = p.added_mass_matrix();
        Self {
            mass: text(p.mass),
            gravity: text(p.gravity),
            buoyancy: p.buoyancy.map(text).unwrap_or_default(),
            inertia: texts(&[p.ix, p.iy, p.iz]),
            r_g: texts(&[p.xg, p.yg, p.zg]),
            r_b: texts(&[p.xb, p.yb, p.zb]),
            full_added_mass: p.added_mass_matrix.is_some(),
            added_mass: texts(&p.added_mass),
            added_mass_matrix: std::array::from_fn(|i| std::array::from_fn(|j| text(m_a[(i, j)]))),
            linear_damping: texts(&p.linear_damping),
            quadratic_drag: texts(&p.quadratic_drag),
            munk_moments: p.munk_moments,
        }
    }

    /// The parameters typed, starting from `base` (fields the panel does not show keep its values).
    pub(super) fn params(
        &self,
        base: &AuvParams,
        field: &str,
        errs: &mut Vec<String>,
    ) -> AuvParams {
        let mut num = |name: &str, t: &str, old: f64| {
            parse(&format!("{field}.{name}"), t, errs).unwrap_or(old)
        };
        let mut p = base.clone();
        p.mass = num("mass", &self.mass, p.mass);
        p.gravity = num("gravity", &self.gravity, p.gravity);
        p.buoyancy = if self.buoyancy.trim().is_empty() {
            None
        } else {
            Some(num("buoyancy", &self.buoyancy, p.buoyancy_n()))
        };
        let [ix, iy, iz] = &self.inertia;
        p.ix = num("ix", ix, p.ix);
        p.iy = num("iy", iy, p.iy);
        p.iz = num("iz", iz, p.iz);
        let [xg, yg, zg] = &self.r_g;
        p.xg = num("xg", xg, p.xg);
        p.yg = num("yg", yg, p.yg);
        p.zg = num("zg", zg, p.zg);
        let [xb, yb, zb] = &self.r_b;
        p.xb = num("xb", xb, p.xb);
        p.yb = num("yb", yb, p.yb);
        p.zb = num("zb", zb, p.zb);
        for (name, typed, values) in [
            (
                "linear_damping",
                &self.linear_damping,
                &mut p.linear_damping,
            ),
            (
                "quadratic_drag",
                &self.quadratic_drag,
                &mut p.quadratic_drag,
            ),
        ] {
            for (k, (t, v)) in typed.iter().zip(values.iter_mut()).enumerate() {
                *v = num(&format!("{name}[{k}]"), t, *v);
            }
        }
        if self.full_added_mass {
            let old = p.added_mass_matrix();
            let mut rows = [[0.0; 6]; 6];
            for (i, row) in rows.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = num(
                        &format!("added_mass_matrix[{i}][{j}]"),
                        &self.added_mass_matrix[i][j],
                        old[(i, j)],
                    );
                }
            }
            // The diagonal kept beside the full matrix (the model reads the matrix).
            p.added_mass = std::array::from_fn(|k| rows[k][k]);
            p.added_mass_matrix = Some(Box::new(rows));
        } else {
            for (k, (t, v)) in self
                .added_mass
                .iter()
                .zip(p.added_mass.iter_mut())
                .enumerate()
            {
                *v = num(&format!("added_mass[{k}]"), t, *v);
            }
            p.added_mass_matrix = None;
        }
        p.munk_moments = self.munk_moments;
        p
    }
}

/// `t` as a number, or an error naming `field` (the text is kept in the draft either way).
pub(super) fn parse(field: &str, t: &str, errs: &mut Vec<String>) -> Option<f64> {
    match t.trim().parse::<f64>() {
        Ok(x) => Some(x),
        Err(_) => {
            errs.push(format!(
                "error: {field}: \"{t}\" is not a number (fix: type a number such as 1.5 or 2e-3)"
            ));
            None
        }
    }
}

impl Draft {
    pub(super) fn new(s: &Scenario, source: usize, all: bool) -> Option<Self> {
        let f = s.followers.get(source)?;
        let model = match &f.model {
            ModelSpec::Auv { params } => ModelDraft::Auv(Box::new(AuvDraft::new(params))),
            ModelSpec::DoubleIntegrator { mass } => {
                ModelDraft::DoubleIntegrator { mass: text(*mass) }
            }
            ModelSpec::TwoLinkArm { params } => ModelDraft::TwoLink(params.clone()),
        };
        let current = if all {
            s.current.as_ref()
        } else {
            s.follower_current(source)
        };
        let m = s.dim;
        let act = f.actuator.as_ref();
        let limits = |v: Option<&Vec<f64>>| -> Vec<String> {
            (0..m)
                .map(|k| {
                    v.and_then(|v| v.get(k))
                        .map(|x| text(*x))
                        .unwrap_or_default()
                })
                .collect()
        };
        Some(Self {
            source,
            model,
            current_on: current
                .is_some_and(|c| c.velocity.iter().any(|v| *v != 0.0) || !c.terms.is_empty()),
            current: std::array::from_fn(|k| {
                text(
                    current
                        .and_then(|c| c.velocity.get(k).copied())
                        .unwrap_or(0.0),
                )
            }),
            current_terms: current.map(|c| c.terms.clone()).unwrap_or_default(),
            actuator_on: act.is_some(),
            tau_max: limits(act.and_then(|a| a.tau_max.as_ref())),
            rate_max: limits(act.and_then(|a| a.rate_max.as_ref())),
            lag_secs: text(act.map_or(0.0, |a| a.lag_secs)),
        })
    }

    /// The scenario `s` with this draft written into the `targets`, or the fields that do not parse.
    pub(super) fn apply_to(
        &self,
        s: &Scenario,
        targets: &[usize],
        all: bool,
    ) -> Result<Scenario, String> {
        let mut errs = Vec::new();
        let mut out = s.clone();
        let field = |i: usize| format!("followers[{i}]");
        let source_field = field(self.source);
        let base = s.followers.get(self.source).ok_or("no such follower")?;
        let model = match (&self.model, &base.model) {
            (ModelDraft::Auv(d), ModelSpec::Auv { params }) => ModelSpec::Auv {
                params: d.params(params, &format!("{source_field}.model.params"), &mut errs),
            },
            (ModelDraft::DoubleIntegrator { mass }, ModelSpec::DoubleIntegrator { mass: old }) => {
                ModelSpec::DoubleIntegrator {
                    mass: parse(&format!("{source_field}.model.mass"), mass, &mut errs)
                        .unwrap_or(*old),
                }
            }
            (_, other) => other.clone(),
        };
        let mut vec_of = |name: &str, v: &[String]| -> Option<Vec<f64>> {
            if v.iter().all(|t| t.trim().is_empty()) {
                return None;
            }
            Some(
                v.iter()
                    .enumerate()
                    .map(|(k, t)| {
                        parse(
                            &format!("{source_field}.actuator.{name}[{k}]"),
                            t,
                            &mut errs,
                        )
                        .unwrap_or(f64::NAN)
                    })
                    .collect(),
            )
        };
        let actuator = self.actuator_on.then(|| ActuatorSpec {
            tau_max: vec_of("tau_max", &self.tau_max),
            rate_max: vec_of("rate_max", &self.rate_max),
            lag_secs: 0.0,
        });
        let actuator = actuator.map(|mut a| {
            a.lag_secs = parse(
                &format!("{source_field}.actuator.lag_secs"),
                &self.lag_secs,
                &mut errs,
            )
            .unwrap_or(0.0);
            a
        });
        let is_auv = matches!(self.model, ModelDraft::Auv(_));
        let current = if self.current_on {
            let mut v = [0.0; 3];
            for (k, (t, x)) in self.current.iter().zip(v.iter_mut()).enumerate() {
                let path = if all {
                    format!("current.velocity[{k}]")
                } else {
                    format!("{source_field}.current.velocity[{k}]")
                };
                *x = parse(&path, t, &mut errs).unwrap_or(0.0);
            }
            Some(CurrentSpec {
                velocity: v.to_vec(),
                terms: self.current_terms.clone(),
            })
        } else {
            None
        };
        if !errs.is_empty() {
            return Err(errs.join("\n"));
        }
        if all && is_auv {
            out.current = current.clone();
        }
        for &i in targets {
            let Some(f) = out.followers.get_mut(i) else {
                continue;
            };
            f.model = model.clone();
            f.actuator = actuator.clone();
            if is_auv {
                f.current = if all {
                    None
                } else {
                    own_current(current.clone(), s.current.as_ref())
                };
            }
        }
        Ok(out)
    }
}

/// A follower's own current for the effective current `wanted`, given the scenario's: none when the
/// scenario's is the one wanted, still water (zero) to switch the scenario's off.
pub(super) fn own_current(
    wanted: Option<CurrentSpec>,
    scenario: Option<&CurrentSpec>,
) -> Option<CurrentSpec> {
    match (wanted, scenario) {
        (w, s) if w.as_ref() == s => None,
        (None, Some(_)) => Some(CurrentSpec::constant([0.0; 3])),
        (w, _) => w,
    }
}

/// Followers a target edits: one, or all followers with the first follower's model kind.
pub(super) fn targets(s: &Scenario, target: Target) -> Vec<usize> {
    match target {
        Some(i) => (i < s.followers.len()).then_some(i).into_iter().collect(),
        None => {
            let Some(kind) = s.followers.first().map(FollowerSpec::model_kind) else {
                return Vec::new();
            };
            (0..s.followers.len())
                .filter(|&i| s.followers[i].model_kind() == kind)
                .collect()
        }
    }
}

/// "all AUV followers", "all two-link-arm followers".
pub(super) fn all_label(s: &Scenario) -> String {
    match s.followers.first().map(|f| &f.model) {
        Some(ModelSpec::Auv { .. }) => "all AUV followers".into(),
        Some(ModelSpec::DoubleIntegrator { .. }) => "all point-mass followers".into(),
        Some(ModelSpec::TwoLinkArm { .. }) => "all two-link-arm followers".into(),
        None => "all followers".into(),
    }
}
