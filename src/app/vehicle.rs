//! The Vehicle panel: one follower's plant (or all followers of the first one's kind) with its units —
//! for the AUV mass and weight W, buoyancy B, r_g, r_b, inertias, the added-mass matrix M_A, damping,
//! drag and the Munk moments; its ocean current; and its actuator (τ_max, rate_max, lag) with the share
//! of time saturated so far.
//!
//! Edits are typed into a draft of text fields, so nothing typed is lost when an edit is refused.
//! "Apply" writes the draft into a copy of the running scenario and starts a new run from it through
//! `Run::new`, i.e. the CLI's own validation (`sim::validate`): plant parameters are compiled once per
//! run (unlike gains and edges, the core has no live swap for them), so an applied edit re-simulates
//! from t = 0 with the current gains and topology, as a new dt does. A refused edit leaves the run as it
//! was and shows the report (every field at fault, with its fix) in the app's banner.

use super::{ContainmentApp, HISTORY_BYTES, theme};
use crate::sim::actuator::ActuatorSpec;
use crate::sim::current::CurrentSpec;
use crate::sim::models::AuvParams;
use crate::sim::scenario::{FollowerSpec, ModelSpec};
use crate::sim::{Run, Scenario, metrics};
use egui::RichText;

/// Which followers the panel edits: one, or (`None`) every follower of the first follower's model kind.
pub type Target = Option<usize>;

/// Width of a number field [px].
const FIELD_WIDTH: f32 = 60.0;
/// Width of a field in the 6×6 M_A grid [px].
const MATRIX_FIELD_WIDTH: f32 = 50.0;
/// Followers whose saturation share is listed at most.
const SATURATION_LISTED: usize = 20;
/// The AUV's degrees of freedom as the rows of the M_A / damping table show them.
const DOF: [&str; 6] = ["surge", "sway", "heave", "roll", "pitch", "yaw"];

/// The panel's state: the target and the draft being typed.
#[derive(Clone, Debug, Default)]
pub struct VehiclePanel {
    target: Target,
    draft: Option<Draft>,
    /// The last refusal, shown in the panel (the banner shows it too).
    error: Option<String>,
}

impl VehiclePanel {
    /// The followers being edited.
    pub fn target(&self) -> Target {
        self.target
    }

    /// The last refused edit's report, if the draft has not been applied since.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }
}

/// What the user is typing: one text per number.
#[derive(Clone, Debug, PartialEq)]
struct Draft {
    /// The follower the draft was read from.
    source: usize,
    model: ModelDraft,
    current_on: bool,
    current: [String; 3],
    /// Slow sinusoids of the current, kept as they are (not edited here).
    current_terms: Vec<crate::sim::leaders::SineTerm>,
    actuator_on: bool,
    tau_max: Vec<String>,
    rate_max: Vec<String>,
    lag_secs: String,
}

#[derive(Clone, Debug, PartialEq)]
enum ModelDraft {
    Auv(Box<AuvDraft>),
    DoubleIntegrator {
        mass: String,
    },
    /// Shown, not edited.
    TwoLink(crate::sim::models::TwoLinkParams),
}

#[derive(Clone, Debug, PartialEq)]
struct AuvDraft {
    mass: String,
    gravity: String,
    /// Empty: B = W (neutral).
    buoyancy: String,
    inertia: [String; 3],
    r_g: [String; 3],
    r_b: [String; 3],
    full_added_mass: bool,
    added_mass: [String; 6],
    added_mass_matrix: [[String; 6]; 6],
    linear_damping: [String; 6],
    quadratic_drag: [String; 6],
    munk_moments: bool,
}

/// A number as typed back exactly (Rust's shortest round-trip form), so an untouched field
/// applies the value it showed.
fn text(x: f64) -> String {
    format!("{x}")
}

fn texts<const N: usize>(v: &[f64; N]) -> [String; N] {
    v.map(text)
}

impl AuvDraft {
    fn new(p: &AuvParams) -> Self {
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
    fn params(&self, base: &AuvParams, field: &str, errs: &mut Vec<String>) -> AuvParams {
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
fn parse(field: &str, t: &str, errs: &mut Vec<String>) -> Option<f64> {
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
    fn new(s: &Scenario, source: usize, all: bool) -> Option<Self> {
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
    fn apply_to(&self, s: &Scenario, targets: &[usize], all: bool) -> Result<Scenario, String> {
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
fn own_current(wanted: Option<CurrentSpec>, scenario: Option<&CurrentSpec>) -> Option<CurrentSpec> {
    match (wanted, scenario) {
        (w, s) if w.as_ref() == s => None,
        (None, Some(_)) => Some(CurrentSpec::constant([0.0; 3])),
        (w, _) => w,
    }
}

/// Followers a target edits: one, or all followers with the first follower's model kind.
fn targets(s: &Scenario, target: Target) -> Vec<usize> {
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
fn all_label(s: &Scenario) -> String {
    match s.followers.first().map(|f| &f.model) {
        Some(ModelSpec::Auv { .. }) => "all AUV followers".into(),
        Some(ModelSpec::DoubleIntegrator { .. }) => "all point-mass followers".into(),
        Some(ModelSpec::TwoLinkArm { .. }) => "all two-link-arm followers".into(),
        None => "all followers".into(),
    }
}

/// A number field named `name` for accessibility (and tests).
fn field(ui: &mut egui::Ui, value: &mut String, name: &str, width: f32) -> egui::Response {
    ui.add(egui::TextEdit::singleline(value).desired_width(width))
        .accessible_name(name)
}

/// A grid row: a label with its unit (hover: what it means) and number fields.
fn row(
    ui: &mut egui::Ui,
    label: &str,
    unit: &str,
    values: &mut [String],
    names: &[String],
    hover: &str,
) {
    ui.label(format!("{label} [{unit}]")).on_hover_text(hover);
    ui.horizontal(|ui| {
        for (v, n) in values.iter_mut().zip(names) {
            field(ui, v, n, FIELD_WIDTH);
        }
    });
    ui.end_row();
}

fn auv_ui(ui: &mut egui::Ui, d: &mut AuvDraft) {
    let weight = d
        .mass
        .trim()
        .parse::<f64>()
        .ok()
        .zip(d.gravity.trim().parse::<f64>().ok());
    egui::Grid::new("auv_params")
        .num_columns(2)
        .spacing([6.0, 4.0])
        .show(ui, |ui| {
            row(
                ui,
                "mass m",
                "kg",
                std::slice::from_mut(&mut d.mass),
                &["mass m [kg]".into()],
                "rigid-body mass; overriding it does not recompute M_A or D",
            );
            ui.label("weight W = m g [N]");
            ui.label(weight.map_or_else(|| "–".into(), |(m, g)| format!("{:.2}", m * g)));
            ui.end_row();
            row(
                ui,
                "buoyancy B",
                "N",
                std::slice::from_mut(&mut d.buoyancy),
                &["buoyancy B [N]".into()],
                "B = ρ g ∇; B > W floats up (Fossen eq. 4.6); empty: B = W, neutrally buoyant",
            );
            if let (Some((m, g)), Ok(b)) = (weight, d.buoyancy.trim().parse::<f64>()) {
                ui.label("B − W [N]");
                ui.label(format!("{:+.2} (> 0: floats up)", b - m * g));
                ui.end_row();
            }
            row(
                ui,
                "gravity g",
                "m/s²",
                std::slice::from_mut(&mut d.gravity),
                &["gravity g [m/s²]".into()],
                "W = m g",
            );
            let names = |p: &str| ["x", "y", "z"].map(|a| format!("{p} {a} [m]")).to_vec();
            row(
                ui,
                "r_g (x, y, z)",
                "m, body",
                &mut d.r_g,
                &names("r_g"),
                "centre of gravity from the body origin (the CB): x forward, y starboard, z down",
            );
            row(
                ui,
                "r_b (x, y, z)",
                "m, body",
                &mut d.r_b,
                &names("r_b"),
                "centre of buoyancy from the body origin",
            );
            let inertia_names = ["I_x", "I_y", "I_z"]
                .map(|a| format!("{a} [kg·m²]"))
                .to_vec();
            row(
                ui,
                "I_x, I_y, I_z",
                "kg·m²",
                &mut d.inertia,
                &inertia_names,
                "moments of inertia about the centre of gravity",
            );
        });
    ui.add_space(4.0);
    ui.horizontal(|ui| {
        ui.checkbox(&mut d.full_added_mass, "full 6×6 M_A")
            .on_hover_text("the full symmetric added-mass matrix (SNAME: M_A = −[X_u̇ …]); off: its diagonal only");
        ui.checkbox(&mut d.munk_moments, "Munk moments")
            .on_hover_text("C_A from the full M_A by the skew-symmetric formula; off: the Munk entries zeroed, as Fossen's remus100.m");
    });
    egui::Grid::new("auv_dof")
        .num_columns(4)
        .spacing([6.0, 3.0])
        .show(ui, |ui| {
            ui.label("");
            ui.label(
                RichText::new(if d.full_added_mass { "" } else { "M_A (diag.)" })
                    .small()
                    .strong(),
            );
            ui.label(RichText::new("D (linear)").small().strong());
            ui.label(RichText::new("drag |ν|ν").small().strong());
            ui.end_row();
            for (k, dof) in DOF.iter().enumerate() {
                ui.label(*dof);
                if d.full_added_mass {
                    ui.label("");
                } else {
                    field(ui, &mut d.added_mass[k], &format!("M_A {dof}"), FIELD_WIDTH);
                }
                field(
                    ui,
                    &mut d.linear_damping[k],
                    &format!("linear damping {dof}"),
                    FIELD_WIDTH,
                );
                field(
                    ui,
                    &mut d.quadratic_drag[k],
                    &format!("quadratic drag {dof}"),
                    FIELD_WIDTH,
                );
                ui.end_row();
            }
        });
    ui.label(
        RichText::new(
            "units: surge–heave kg, N·s/m, N·s²/m²; roll–yaw kg·m², N·m·s/rad, N·m·s²/rad²",
        )
        .small()
        .weak(),
    );
    if d.full_added_mass {
        ui.label(
            RichText::new("M_A [kg, kg·m, kg·m²] (symmetric, positive semidefinite)")
                .small()
                .strong(),
        );
        egui::Grid::new("auv_ma")
            .num_columns(7)
            .spacing([2.0, 2.0])
            .show(ui, |ui| {
                ui.label("");
                for dof in DOF {
                    ui.label(RichText::new(&dof[..2]).small());
                }
                ui.end_row();
                for (i, r) in d.added_mass_matrix.iter_mut().enumerate() {
                    ui.label(RichText::new(&DOF[i][..2]).small());
                    for (j, v) in r.iter_mut().enumerate() {
                        field(
                            ui,
                            v,
                            &format!("M_A row {i} column {j}"),
                            MATRIX_FIELD_WIDTH,
                        );
                    }
                    ui.end_row();
                }
            });
    }
}

fn current_ui(ui: &mut egui::Ui, d: &mut Draft, all: bool) {
    ui.add_space(4.0);
    let scope = if all {
        "every AUV (scenario's current)"
    } else {
        "this follower"
    };
    ui.checkbox(&mut d.current_on, format!("Ocean current on {scope}"));
    if d.current_on {
        egui::Grid::new("current")
            .num_columns(2)
            .spacing([6.0, 4.0])
            .show(ui, |ui| {
                let names = ["north", "east", "down"]
                    .map(|a| format!("current {a} [m/s]"))
                    .to_vec();
                row(
                    ui,
                    "V_c (N, E, D)",
                    "m/s, earth",
                    &mut d.current,
                    &names,
                    "water velocity in the earth frame; enters through ν_r = ν − ν_c",
                );
            });
        if !d.current_terms.is_empty() {
            ui.label(
                RichText::new(format!(
                    "plus {} slow sinusoid(s), kept as the scenario gives them",
                    d.current_terms.len()
                ))
                .small()
                .weak(),
            );
        }
    }
}

fn actuator_ui(ui: &mut egui::Ui, d: &mut Draft, coords: &[&str], auv: bool) {
    ui.add_space(4.0);
    ui.checkbox(&mut d.actuator_on, "Actuator between the law and the plant");
    if !d.actuator_on {
        return;
    }
    egui::Grid::new("actuator")
        .num_columns(3)
        .spacing([6.0, 3.0])
        .show(ui, |ui| {
            ui.label("");
            ui.label(RichText::new("τ_max").small().strong());
            ui.label(RichText::new("rate_max").small().strong());
            ui.end_row();
            for (k, (t, r)) in d.tau_max.iter_mut().zip(d.rate_max.iter_mut()).enumerate() {
                let c = coords.get(k).copied().unwrap_or("?");
                ui.label(c);
                field(ui, t, &format!("tau_max {c}"), FIELD_WIDTH);
                field(ui, r, &format!("rate_max {c}"), FIELD_WIDTH);
                ui.end_row();
            }
        });
    let units = if auv {
        "units: x–z N, N/s; roll–yaw N·m, N·m/s (the law's τ in q-coordinates); empty column: unlimited"
    } else {
        "units: the law's τ per coordinate [N or N·m] and its rate per second; empty column: unlimited"
    };
    ui.label(RichText::new(units).small().weak());
    ui.horizontal(|ui| {
        ui.label("lag T");
        field(ui, &mut d.lag_secs, "lag_secs [s]", FIELD_WIDTH);
        ui.label(RichText::new("s (0: no lag; rate_max needs T > 0)").weak());
    });
}

/// Share of samples saturated, peak commanded and applied effort, per follower with an actuator.
fn saturation_ui(ui: &mut egui::Ui, run: &Run, targets: &[usize]) {
    let s = run.sim().scenario();
    let with: Vec<usize> = targets
        .iter()
        .copied()
        .filter(|&i| s.followers.get(i).is_some_and(|f| f.actuator.is_some()))
        .collect();
    if with.is_empty() {
        return;
    }
    ui.add_space(4.0);
    ui.label(RichText::new("Saturation so far (at the recorded samples)").strong());
    let (cmd_force, cmd_moment) = run.max_effort();
    let tally = run.actuation();
    for &i in with.iter().take(SATURATION_LISTED) {
        let name = s.followers.get(i).map_or("?", |f| f.name.as_str());
        let share = tally
            .saturated_fraction(i)
            .map_or_else(|| "–".into(), |f| format!("{:.1} %", 100.0 * f));
        let peak = |v: &[f64]| v.get(i).copied().unwrap_or(0.0);
        ui.label(
            RichText::new(format!(
                "{name}: saturated {share} of the time; peak ‖force‖ commanded {:.1} N, applied {:.1} N; ‖moment‖ {:.2} / {:.2} N·m",
                peak(cmd_force),
                peak(&tally.max_applied_force),
                peak(cmd_moment),
                peak(&tally.max_applied_moment),
            ))
            .small(),
        );
    }
    if with.len() > SATURATION_LISTED {
        ui.label(RichText::new(format!("… and {} more", with.len() - SATURATION_LISTED)).small());
    }
}

impl ContainmentApp {
    /// The vehicle panel's state (tests).
    pub fn vehicle_panel(&self) -> &VehiclePanel {
        &self.vehicle
    }

    /// The Vehicle side tab.
    pub(super) fn vehicle_tab(&mut self, ui: &mut egui::Ui) {
        let dark = self.settings.dark;
        let s = self.run.sim().scenario();
        let nf = s.followers.len();
        if self.vehicle.target.is_some_and(|i| i >= nf) {
            self.vehicle.target = None;
            self.vehicle.draft = None;
        }
        let mut target = self.vehicle.target;
        ui.horizontal(|ui| {
            ui.label("Vehicle of");
            let current = target
                .and_then(|i| s.followers.get(i).map(|f| f.name.clone()))
                .unwrap_or_else(|| all_label(s));
            egui::ComboBox::from_id_salt("vehicle_target")
                .selected_text(current)
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut target, None, all_label(s));
                    let names: Vec<&str> = s.followers.iter().map(|f| f.name.as_str()).collect();
                    super::widgets::filtered_follower_rows(ui, &names, "", 12.0, |ui, i| {
                        if let Some(n) = names.get(i) {
                            ui.selectable_value(&mut target, Some(i), *n);
                        }
                    });
                })
                .response
                .accessible_name("vehicle of");
        });
        if target != self.vehicle.target {
            self.vehicle.target = target;
            self.vehicle.draft = None;
            self.vehicle.error = None;
        }
        let all = target.is_none();
        let tg = targets(s, target);
        let Some(&source) = tg.first() else {
            ui.label("no follower");
            return;
        };
        if self
            .vehicle
            .draft
            .as_ref()
            .is_none_or(|d| d.source != source)
        {
            self.vehicle.draft = Draft::new(s, source, all);
        }
        let coords = metrics::coordinate_names(self.run.sim());
        let Some(draft) = self.vehicle.draft.as_mut() else {
            return;
        };
        let kind_line = match &draft.model {
            ModelDraft::Auv(_) => {
                "REMUS-100-class AUV, 6 DOF (Fossen's body-frame model; η = [x, y, z, φ, θ, ψ], z down)"
            }
            ModelDraft::DoubleIntegrator { .. } => {
                "double integrator (point mass, M = m·I, no gravity, no friction)"
            }
            ModelDraft::TwoLink(_) => "planar two-link arm (2 joints, gravity in the arm's plane)",
        };
        ui.label(RichText::new(kind_line).small());
        if all && tg.len() > 1 {
            ui.label(
                RichText::new(format!(
                    "Shown: {}'s values. Applying gives all {} of them these values.",
                    s.followers[source].name,
                    tg.len()
                ))
                .small()
                .weak(),
            );
        }
        match &mut draft.model {
            ModelDraft::Auv(d) => auv_ui(ui, d),
            ModelDraft::DoubleIntegrator { mass } => {
                ui.horizontal(|ui| {
                    ui.label("mass m");
                    field(ui, mass, "mass m [kg]", FIELD_WIDTH);
                    ui.label(RichText::new("kg").weak());
                });
            }
            ModelDraft::TwoLink(p) => {
                ui.label(
                    RichText::new(format!(
                        "m1 = {} kg, m2 = {} kg, l1 = {} m, l2 = {} m, lc1 = {} m, lc2 = {} m, I1 = {:.4} kg·m², I2 = {:.4} kg·m², g = {} m/s², friction {} / {} N·m·s/rad (edit them in the scenario file)",
                        p.m1, p.m2, p.l1, p.l2, p.lc1, p.lc2, p.i1, p.i2, p.gravity, p.friction1, p.friction2
                    ))
                    .small(),
                );
            }
        }
        let auv = matches!(draft.model, ModelDraft::Auv(_));
        if auv {
            current_ui(ui, draft, all);
        }
        actuator_ui(ui, draft, &coords, auv);
        ui.add_space(6.0);
        let mut apply = false;
        let mut revert = false;
        ui.horizontal(|ui| {
            apply = ui
                .button("Apply (re-simulates from t = 0)")
                .on_hover_text("Plant parameters are fixed during a run: a new run starts at t = 0 with the current gains and topology")
                .clicked();
            revert = ui.button("Revert to the running vehicle").clicked();
        });
        ui.label(
            RichText::new("Validated as the CLI validates a scenario file; a refused edit keeps the run and what you typed.")
                .small()
                .weak(),
        );
        if let Some(e) = &self.vehicle.error {
            ui.colored_label(theme::error_text(dark), e);
        }
        if revert {
            self.vehicle.draft = None;
            self.vehicle.error = None;
        } else if apply {
            let _ = self.apply_vehicle_draft();
        }
        saturation_ui(ui, &self.run, &tg);
    }

    /// Apply the Vehicle panel's draft: a new run from t = 0 of the scenario with the edited plant,
    /// validated by `sim::validate`; on refusal the run is untouched and the banner names the fields.
    pub fn apply_vehicle_draft(&mut self) -> Result<(), String> {
        let s = self.run.sim().scenario();
        let target = self.vehicle.target;
        let tg = targets(s, target);
        let Some(draft) = &self.vehicle.draft else {
            return Err("nothing to apply".into());
        };
        let who = target
            .and_then(|i| s.followers.get(i).map(|f| f.name.clone()))
            .unwrap_or_else(|| all_label(s));
        let result = draft.apply_to(s, &tg, target.is_none()).and_then(|edited| {
            // The errors only: the scenario's warnings are not about this edit.
            Run::new(&edited, HISTORY_BYTES).map_err(|r| {
                r.errors
                    .iter()
                    .map(|e| format!("error: {e}"))
                    .collect::<Vec<_>>()
                    .join("\n")
            })
        });
        match result {
            Ok(run) => {
                self.install_run(run, false);
                self.vehicle.error = None;
                self.vehicle.draft = None;
                self.error = None;
                self.notice = Some(format!(
                    "vehicle of {who} changed: the run restarted at t = 0"
                ));
                Ok(())
            }
            Err(report) => {
                let msg = theme::plain(&format!(
                    "The vehicle edit ({who}) was not applied; the run is unchanged.\n{}",
                    report.trim_end()
                ));
                self.vehicle.error = Some(msg.clone());
                self.error = Some(msg.clone());
                Err(msg)
            }
        }
    }

    /// Whether the Vehicle panel holds a draft (it is built when the tab is first shown).
    pub fn vehicle_draft_is_open(&self) -> bool {
        self.vehicle.draft.is_some()
    }
}
