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

mod draft;

use super::{ContainmentApp, HISTORY_BYTES, theme};
use crate::sim::{Run, metrics};
use draft::{AuvDraft, Draft, ModelDraft, all_label, targets};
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
