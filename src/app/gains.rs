//! The live gain panel: sliders for k_s (diagonal), χ (diagonal), α1 and α2, for all followers
//! or one, applied with `Simulation::set_gains` between steps (the run keeps going), and
//! Theorem 1's sufficient conditions (17)–(18) beside them, shown but never enforced.

use super::theme;
use crate::sim::Run;
use crate::sim::controller::FollowerGains;
use crate::sim::metrics;
use crate::sim::scenario::{GainSpec, MatrixSpec};
use egui::{RichText, SliderClamping};

/// Theorem 1's conditions for one gain set.
#[derive(Clone, Debug, PartialEq)]
pub struct Conditions {
    /// (17): α1 > 1/2.
    pub alpha1_ok: bool,
    /// (17): α2 > 1/2.
    pub alpha2_ok: bool,
    /// λ_min of the symmetric part of k_s (> 0: positive definite).
    pub k_s_min_eig: f64,
    /// λ_min(χ).
    pub chi_min: f64,
    /// α2 (for (18)'s text).
    pub alpha2: f64,
}

impl Conditions {
    /// Evaluate for the controller's form of the gains (cheap: m ≤ 6).
    pub fn of(g: &FollowerGains) -> Self {
        let m = g.chi.len();
        let k = g.k_s();
        let sym = nalgebra::DMatrix::from_fn(m, m, |a, b| {
            0.5 * (k.get(a * m + b).copied().unwrap_or(0.0)
                + k.get(b * m + a).copied().unwrap_or(0.0))
        });
        let k_min = if m == 0 {
            f64::NAN
        } else {
            sym.symmetric_eigenvalues()
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        };
        Self {
            alpha1_ok: g.alpha1 > 0.5,
            alpha2_ok: g.alpha2 > 0.5,
            k_s_min_eig: k_min,
            chi_min: g.chi.iter().copied().fold(f64::INFINITY, f64::min),
            alpha2: g.alpha2,
        }
    }

    /// Both parts of (17) hold.
    pub fn holds_17(&self) -> bool {
        self.alpha1_ok && self.alpha2_ok
    }

    /// What (18) needs (not decidable from the scenario: Δa, Δb bound the unknown N_d and Ṅ_d).
    pub fn text_18(&self) -> String {
        format!(
            "(18) needs ‖Δa‖∞ + ‖Δb‖∞ / α2 < λ_min(chi), i.e. ‖Δa‖∞ + ‖Δb‖∞/{:.3} < {:.4}",
            self.alpha2, self.chi_min
        )
    }
}

/// Which followers the sliders act on.
pub type Target = Option<usize>;

/// The effective gains of the target (the defaults for "all").
pub fn target_spec(run: &Run, target: Target) -> Option<GainSpec> {
    let s = run.sim().scenario();
    match target {
        None => Some(s.controller.gains.clone()),
        Some(i) => s.follower_gains(i),
    }
}

/// Replace the diagonal of a matrix spec, keeping off-diagonal entries of a full matrix.
fn with_diagonal(spec: &MatrixSpec, diag: &[f64], m: usize) -> MatrixSpec {
    match spec.to_dense(m) {
        Some(mut dense) if (0..m).any(|r| (0..m).any(|c| r != c && dense[r * m + c] != 0.0)) => {
            for (k, d) in diag.iter().enumerate().take(m) {
                dense[k * m + k] = *d;
            }
            MatrixSpec::Full((0..m).map(|r| dense[r * m..(r + 1) * m].to_vec()).collect())
        }
        _ => MatrixSpec::Diagonal(diag.to_vec()),
    }
}

/// What the panel did this frame.
#[derive(Default)]
pub struct GainsOutcome {
    /// The gains were changed (and applied).
    pub applied: bool,
    /// An edit was refused; the report's text.
    pub error: Option<String>,
}

/// Rows shown at once in the follower list of the target picker.
const PICKER_ROWS: f32 = 12.0;

/// The followers of the target picker, behind a name filter (above 20 followers), as a virtual
/// list: a frame builds only the rows in view, whatever the swarm's size.
fn follower_rows(ui: &mut egui::Ui, run: &Run, target: &mut Target) {
    let followers = &run.sim().scenario().followers;
    let filter_id = egui::Id::unique("gain_target_filter");
    let mut filter: String = ui.data_mut(|d| d.get_temp(filter_id).unwrap_or_default());
    if followers.len() > 20 {
        ui.add(
            egui::TextEdit::singleline(&mut filter)
                .hint_text("filter, e.g. F12")
                .desired_width(140.0),
        )
        .accessible_name("filter followers");
        ui.data_mut(|d| d.insert_temp(filter_id, filter.clone()));
    }
    let names: Vec<&str> = followers.iter().map(|f| f.name.as_str()).collect();
    super::widgets::filtered_follower_rows(ui, &names, &filter, PICKER_ROWS, |ui, i| {
        if let Some(name) = names.get(i) {
            ui.selectable_value(target, Some(i), *name);
        }
    });
}

/// Draw the gain panel for `target` and apply edits to the running simulation.
pub fn gains_ui(
    ui: &mut egui::Ui,
    run: &mut Run,
    target: &mut Target,
    last_error: &mut Option<String>,
    dark: bool,
) -> GainsOutcome {
    let mut out = GainsOutcome::default();
    let nf = run.sim().num_followers();
    let m = run.sim().dim();
    let coords = metrics::coordinate_names(run.sim());
    let name_of = |i: usize| {
        run.sim()
            .scenario()
            .followers
            .get(i)
            .map(|f| f.name.clone())
    };

    ui.horizontal(|ui| {
        ui.label("Apply to");
        let current = target
            .and_then(name_of)
            .unwrap_or_else(|| "all followers".to_owned());
        egui::ComboBox::from_id_salt("gain_target")
            .selected_text(current)
            .show_ui(ui, |ui| {
                ui.selectable_value(target, None, "all followers");
                follower_rows(ui, run, target);
            })
            .response
            .accessible_name("apply gains to");
    });
    if target.is_some_and(|i| i >= nf) {
        *target = None;
    }
    if target.is_none()
        && run
            .sim()
            .scenario()
            .followers
            .iter()
            .any(|f| !f.gains.is_empty())
    {
        ui.label(
            RichText::new("Editing all followers replaces their individual gains.")
                .small()
                .weak(),
        );
    }

    let Some(spec) = target_spec(run, *target) else {
        ui.label("no such follower");
        return out;
    };
    let (Some(ks_dense), Some(mut chi)) = (spec.k_s.to_dense(m), spec.chi.to_diagonal(m)) else {
        ui.colored_label(
            theme::error_text(dark),
            "these gains do not have the scenario's shape; open a valid scenario",
        );
        return out;
    };
    let mut ks: Vec<f64> = (0..m).map(|k| ks_dense[k * m + k]).collect();
    let (mut a1, mut a2) = (spec.alpha1, spec.alpha2);
    let mut changed = false;

    let slider = |ui: &mut egui::Ui,
                  v: &mut f64,
                  range: std::ops::RangeInclusive<f64>,
                  text: String|
     -> bool {
        ui.add(
            egui::Slider::new(v, range)
                .logarithmic(true)
                .clamping(SliderClamping::Never)
                .text(text),
        )
        .changed()
    };
    egui::CollapsingHeader::new(RichText::new("k_s (diagonal)").strong())
        .id_salt("ks_header")
        .default_open(true)
        .show(ui, |ui| {
            for (k, v) in ks.iter_mut().enumerate() {
                changed |= slider(
                    ui,
                    v,
                    0.01..=1000.0,
                    format!("k_s {}", coords.get(k).copied().unwrap_or("?")),
                );
            }
        });
    egui::CollapsingHeader::new(RichText::new("chi (diagonal)").strong())
        .id_salt("chi_header")
        .default_open(true)
        .show(ui, |ui| {
            for (k, v) in chi.iter_mut().enumerate() {
                changed |= slider(
                    ui,
                    v,
                    0.001..=500.0,
                    format!("chi {}", coords.get(k).copied().unwrap_or("?")),
                );
            }
        });
    ui.label(RichText::new("α1, α2").strong());
    changed |= slider(ui, &mut a1, 0.01..=10.0, "α1".to_owned());
    changed |= slider(ui, &mut a2, 0.01..=10.0, "α2".to_owned());

    if changed {
        let new = GainSpec {
            k_s: with_diagonal(&spec.k_s, &ks, m),
            chi: MatrixSpec::Diagonal(chi),
            alpha1: a1,
            alpha2: a2,
        };
        match run.sim_mut().set_gains(*target, new) {
            Ok(()) => {
                out.applied = true;
                *last_error = None;
                run.refresh_latest();
            }
            Err(report) => {
                let text = theme::plain(&format!("gains not applied:\n{report}"));
                *last_error = Some(text.clone());
                out.error = Some(text);
            }
        }
    }
    if let Some(e) = last_error.as_deref() {
        ui.colored_label(theme::error_text(dark), e);
    }

    ui.add_space(4.0);
    ui.label(RichText::new("Theorem 1 (sufficient conditions)").strong());
    let shown = target.unwrap_or(0);
    let Some(g) = run.sim().gains().get(shown) else {
        return out;
    };
    let c = Conditions::of(g);
    let who = target
        .and_then(|i| {
            run.sim()
                .scenario()
                .followers
                .get(i)
                .map(|f| f.name.clone())
        })
        .unwrap_or_else(|| "all followers".to_owned());
    ui.label(RichText::new(format!("for {who}")).small().weak());
    let verdict = |ui: &mut egui::Ui, ok: bool, text: String| {
        let word = if ok { "holds" } else { "fails" };
        ui.colored_label(theme::verdict(Some(ok), dark), format!("● {text} {word}"));
    };
    verdict(
        ui,
        c.alpha1_ok,
        format!("(17) α1 > ½ (α1 = {:.3}):", g.alpha1),
    );
    verdict(
        ui,
        c.alpha2_ok,
        format!("(17) α2 > ½ (α2 = {:.3}):", g.alpha2),
    );
    verdict(
        ui,
        c.k_s_min_eig > 0.0,
        format!("k_s positive definite (λ_min = {:.4}):", c.k_s_min_eig),
    );
    verdict(
        ui,
        c.chi_min > 0.0,
        format!("chi positive definite (λ_min = {:.4}):", c.chi_min),
    );
    ui.colored_label(theme::verdict(None, dark), format!("○ {} (not decidable here)", c.text_18()))
        .on_hover_text("Δa and Δb bound N_d and its time derivative, which depend on the unknown model and disturbance, so (18) cannot be checked from the scenario.");
    if !c.holds_17() {
        ui.label(
            RichText::new("(17) is sufficient, not necessary: the paper's own gains (α1 = 0.2, α2 = 0.1) break it and still converge.")
                .small()
                .weak(),
        );
    }
    if target.is_none() && nf > 1 {
        let failing = run
            .sim()
            .gains()
            .iter()
            // (17) is about α only: no eigenvalue solve per follower per frame.
            .filter(|g| !(g.alpha1 > 0.5 && g.alpha2 > 0.5))
            .count();
        if failing > 0 {
            ui.label(RichText::new(format!("{failing} of {nf} followers break (17)")).small());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_gains_break_17_but_are_positive_definite() {
        // The paper's α1 = 0.2, α2 = 0.1 fail (17); its k_s and χ are positive definite.
        let g = FollowerGains::new(&[150.0, 0.0, 0.0, 150.0], &[50.0, 50.0], 0.2, 0.1);
        let c = Conditions::of(&g);
        assert!(!c.alpha1_ok && !c.alpha2_ok && !c.holds_17());
        assert!((c.k_s_min_eig - 150.0).abs() < 1e-9);
        assert_eq!(c.chi_min, 50.0);
        assert!(c.text_18().starts_with("(18)"));
    }

    #[test]
    fn editing_the_diagonal_keeps_a_full_matrix_full() {
        // Off-diagonal entries of a full k_s survive a diagonal edit; a diagonal stays diagonal.
        let full = MatrixSpec::Full(vec![vec![1.0, 0.5], vec![0.5, 2.0]]);
        assert_eq!(
            with_diagonal(&full, &[3.0, 4.0], 2),
            MatrixSpec::Full(vec![vec![3.0, 0.5], vec![0.5, 4.0]])
        );
        assert_eq!(
            with_diagonal(&MatrixSpec::Scalar(2.0), &[3.0, 4.0], 2),
            MatrixSpec::Diagonal(vec![3.0, 4.0])
        );
    }
}
