//! Whole-experiment links in the app: "Copy link" writes the experiment (scenario with live
//! edits, Compare mode's variants, the time being looked at, camera, plots, tab) as a
//! [`crate::link`] fragment; opening one (the page's `#e=…`, `containment --open`, the
//! "Open link…" window) rebuilds the scenario, runs it from t = 0 to the stored time at full
//! speed and pauses there, so the state is that of a fresh run. A link that cannot be opened
//! leaves the current run as it was and says why in the banner.

use super::{ContainmentApp, SideTab, plots::PlotSettings, theme, view3d::View3d};
use crate::link::Experiment;
use crate::sim::scenario::{Scenario, VariantSpec};
use serde::{Deserialize, Serialize};

/// How long a seek to a link's time may step within one frame [s]; the rest waits for the next.
const SEEK_FRAME_SECS: f64 = 0.05;

/// The part of the app's state a link carries besides the scenario.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
struct LinkView {
    /// The 3D view's camera and toggles.
    view3d: View3d,
    /// Plot tab, window and hull-distance kind.
    plots: PlotSettings,
    /// Followers drawn in the plots.
    plotted: Vec<usize>,
    /// The side panel's tab.
    tab: SideTab,
}

impl Default for LinkView {
    fn default() -> Self {
        Self {
            view3d: View3d::default(),
            plots: PlotSettings::default(),
            plotted: Vec::new(),
            tab: SideTab::Gains,
        }
    }
}

/// Debounced change detection for the page address: the experiment as last written, and a
/// different one being watched until it has stayed the same for [`DEBOUNCE_SECS`].
#[derive(Default)]
pub struct LinkSync {
    /// The experiment when last written (or first seen).
    last: Option<LinkKey>,
    /// A different experiment and when it was first seen [s, the caller's clock].
    pending: Option<(LinkKey, f64)>,
}

impl LinkSync {
    /// Whether a change is waiting to settle (a paused app should draw a frame again soon).
    pub fn waiting(&self) -> bool {
        self.pending.is_some()
    }
}

/// What a change of the address is judged on: the running scenario, Compare mode's variants and
/// the view as JSON (the camera target left out while the camera follows the hull: it moves by
/// itself). Not the time.
struct LinkKey(Scenario, Vec<VariantSpec>, String);

/// How long the experiment must stay unchanged before the address follows it [s].
const DEBOUNCE_SECS: f64 = 1.0;

/// The "Open link…" window's text and why the last try failed.
#[derive(Default)]
pub struct OpenLinkForm {
    /// Whether the window is open.
    pub open: bool,
    /// The pasted link.
    pub text: String,
    /// Why the last link could not be opened.
    pub error: Option<String>,
}

impl ContainmentApp {
    /// The scenario as the link carries it: the running one with every live edit, and Compare
    /// mode's variants (none when it is off).
    fn shared_scenario(&self) -> Scenario {
        let mut s = self.run.sim().scenario().clone();
        s.variants = self.shared_variants();
        s
    }

    /// Compare mode's base row and variants as a scenario's `[[variants]]` (none when it is off).
    fn shared_variants(&self) -> Vec<VariantSpec> {
        if self.compare.is_active() {
            std::iter::once(VariantSpec {
                name: self.compare.base_name().to_owned(),
                set: Vec::new(),
            })
            .chain(self.compare.entries().iter().map(|e| e.spec.clone()))
            .collect()
        } else {
            Vec::new()
        }
    }

    /// The experiment being looked at, as a link carries it.
    pub fn experiment(&self) -> Experiment {
        let t = self.scrub.unwrap_or_else(|| self.run.sim().time_secs());
        let mut exp = Experiment::describe(self.origin.clone(), &self.shared_scenario(), t);
        exp.view = Some(self.view_value());
        exp
    }

    /// The view a link carries, as JSON.
    fn view_value(&self) -> serde_json::Value {
        let view = LinkView {
            view3d: self.settings.view3d.clone(),
            plots: self.settings.plots.clone(),
            plotted: self.plot_followers.clone(),
            tab: self.settings.side_tab,
        };
        serde_json::to_value(view).unwrap_or_default()
    }

    /// The view as change detection sees it (see [`LinkKey`]).
    fn view_key(&self) -> String {
        let mut v = self.view_value();
        if self.settings.view3d.follow
            && let Some(camera) = v
                .pointer_mut("/view3d/camera")
                .and_then(|c| c.as_object_mut())
        {
            camera.remove("target");
        }
        v.to_string()
    }

    fn link_key_matches(&self, key: &LinkKey, view: &str) -> bool {
        key.2 == view && key.1 == self.shared_variants() && key.0 == *self.run.sim().scenario()
    }

    /// Call now and then with a clock `now_secs`: `Some(fragment)` once the experiment (scenario,
    /// variants, view; not the time) has changed and then stayed the same for [`DEBOUNCE_SECS`],
    /// so the page address can follow it as a new history entry. The first call only remembers.
    pub fn link_change(&mut self, sync: &mut LinkSync, now_secs: f64) -> Option<String> {
        if self.seek.is_some() {
            return None;
        }
        let view = self.view_key();
        let key = |app: &Self, view: String| {
            LinkKey(
                app.run.sim().scenario().clone(),
                app.shared_variants(),
                view,
            )
        };
        match &sync.last {
            None => {
                sync.last = Some(key(self, view));
                return None;
            }
            Some(last) if self.link_key_matches(last, &view) => {
                sync.pending = None;
                return None;
            }
            Some(_) => {}
        }
        match &sync.pending {
            Some((pending, since)) if self.link_key_matches(pending, &view) => {
                if now_secs - since < DEBOUNCE_SECS {
                    return None;
                }
                sync.last = sync.pending.take().map(|(k, _)| k);
                Some(self.experiment().to_fragment())
            }
            _ => {
                sync.pending = Some((key(self, view), now_secs));
                None
            }
        }
    }

    /// The link of the experiment: `base_url` (the page's address on the web, empty natively)
    /// and the fragment.
    pub fn experiment_link(&self, base_url: &str) -> String {
        self.experiment().to_link(base_url)
    }

    /// Open a link (a page address with `#e=…`, or the fragment): its scenario replaces the run,
    /// which then steps to the link's time at full speed and pauses. On error the run is
    /// unchanged and the message is returned and shown in the banner.
    pub fn open_link(&mut self, text: &str) -> Result<(), String> {
        let opened = Experiment::parse(text).and_then(|exp| Ok((exp.scenario()?, exp)));
        let (scenario, exp) = match opened {
            Ok(pair) => pair,
            Err(e) => {
                let msg = theme::plain(&format!(
                    "This link could not be opened; the current run is unchanged. {e}"
                ));
                self.error = Some(msg.clone());
                return Err(msg);
            }
        };
        self.load_scenario(scenario, "a link")?;
        self.origin = exp.base;
        if let Some(view) = exp
            .view
            .and_then(|v| serde_json::from_value::<LinkView>(v).ok())
        {
            self.settings.view3d = view.view3d;
            self.settings.view3d.keep_camera();
            self.settings.plots = view.plots;
            self.settings.side_tab = view.tab;
            let nf = self.run.sim().num_followers();
            let plotted: Vec<usize> = view.plotted.into_iter().filter(|&i| i < nf).collect();
            if !plotted.is_empty() {
                self.plot_followers = plotted;
            }
        }
        self.seek = Some(exp.t);
        self.notice = Some(format!("opened a link: running to t = {} s", exp.t));
        Ok(())
    }

    /// The last link "Copy link" made.
    pub fn last_link(&self) -> Option<&str> {
        self.last_link.as_deref()
    }

    /// Show only the 3D view, the play button and the plots (`?ui=minimal`), or everything.
    pub fn set_minimal(&mut self, minimal: bool) {
        self.minimal = minimal;
    }

    /// Whether the run is still stepping to a link's time.
    pub fn seeking(&self) -> bool {
        self.seek.is_some()
    }

    /// Step toward the link's time for at most [`SEEK_FRAME_SECS`] of this frame; pause there.
    pub(super) fn advance_seek(&mut self, elapsed: &dyn Fn() -> f64) {
        let Some(t) = self.seek else { return };
        let target = (t / self.run.sim().dt_secs()).round() as u64;
        self.scrub = None;
        while self.run.sim().step_index() < target {
            let r = if self.compare.is_active() {
                super::stepper::Steps::step(&mut self.compare.lockstep(&mut self.run))
            } else {
                self.run.step()
            };
            if let Err(e) = r {
                self.seek = None;
                self.stopped_with(e);
                return;
            }
            if self.run.sim().step_index().is_multiple_of(64) && elapsed() >= SEEK_FRAME_SECS {
                return;
            }
        }
        self.seek = None;
        self.set_playing(false);
    }

    /// The "Open link…" window: paste a link, open it.
    pub(super) fn open_link_window(&mut self, ctx: &egui::Context) {
        if !self.link_form.open {
            return;
        }
        let mut open = true;
        let mut go = false;
        egui::Window::new("Open link")
            .open(&mut open)
            .collapsible(false)
            .resizable(true)
            .default_width(520.0)
            .show(ctx, |ui| {
                ui.label(
                    "Paste a link made by \"Copy link\" (the page address, or its #e=… part):",
                );
                let edit = ui.add(
                    egui::TextEdit::multiline(&mut self.link_form.text)
                        .desired_rows(3)
                        .desired_width(f32::INFINITY)
                        .hint_text("https://…/#e=…"),
                );
                let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                if let Some(e) = &self.link_form.error {
                    ui.colored_label(theme::error_text(self.settings.dark), e);
                }
                go = ui.button("Open").clicked() || enter;
            });
        if go {
            let text = self.link_form.text.clone();
            match self.open_link(&text) {
                Ok(()) => self.link_form = OpenLinkForm::default(),
                Err(e) => {
                    // The banner and the form say why; the pasted text stays to be corrected.
                    self.link_form.error = Some(e);
                    open = true;
                }
            }
        }
        self.link_form.open &= open;
    }
}
