//! Replacing the run: a scenario, its text, a preset, a generated swarm, a reset or a new dt.
//! Each is validated first; on error the current run is kept and the message (every field at
//! fault, with its fix) is shown and returned.

use super::topology::TopologyEditor;
use super::{ContainmentApp, DEFAULT_PLOTTED, HISTORY_BYTES, plots, theme, vehicle};
use crate::sim::presets::{self, SwarmSpec};
use crate::sim::{Run, Scenario};

impl ContainmentApp {
    /// Replace the run with a new one of `scenario`; on error the current run is untouched and
    /// the message (every field at fault, with its fix) is returned and shown.
    pub fn load_scenario(&mut self, scenario: Scenario, source: &str) -> Result<(), String> {
        match Run::new(&scenario, HISTORY_BYTES) {
            Ok(run) => {
                let nf = run.sim().num_followers();
                self.install_run(run, true);
                self.origin = crate::link::Base::Scenario(Box::new(scenario.clone()));
                self.seek = None;
                self.original = scenario;
                self.source = source.to_owned();
                self.gain_target = None;
                self.gain_error = None;
                self.vehicle = vehicle::VehiclePanel::default();
                self.plot_followers = (0..nf.min(DEFAULT_PLOTTED)).collect();
                self.error = None;
                if self.notice.is_none() {
                    self.notice = Some(format!("loaded {source}"));
                }
                self.settings.view3d.request_fit();
                Ok(())
            }
            Err(report) => {
                let msg = theme::plain(&format!(
                    "{source} is not a valid scenario; the current run is unchanged.\n{report}"
                ));
                self.error = Some(msg.clone());
                Err(msg)
            }
        }
    }

    /// Parse scenario text (TOML, or JSON starting with `{`) named `name` and run it. This is
    /// what opening a file does. On error the current run is untouched and the message is shown.
    pub fn load_scenario_text(&mut self, name: &str, text: &str) -> Result<(), String> {
        match Scenario::parse(text) {
            Ok(s) => self.load_scenario(s, name),
            Err(e) => {
                let msg = theme::plain(&format!(
                    "{name} could not be read; the current run is unchanged.\n{e}"
                ));
                self.error = Some(msg.clone());
                Err(msg)
            }
        }
    }

    /// Run a preset by name.
    pub fn load_preset(&mut self, name: &str) -> Result<(), String> {
        match presets::get(name) {
            Some(s) => {
                self.load_scenario(s, &format!("preset {name}"))?;
                self.origin = crate::link::Base::Preset(name.to_owned());
                Ok(())
            }
            None => {
                let msg = format!(
                    "no preset named {name}; presets: {}",
                    presets::names().join(", ")
                );
                self.error = Some(msg.clone());
                Err(msg)
            }
        }
    }

    /// Generate the swarm `spec` and run it; a spec out of range or an invalid result leaves
    /// the current run untouched, and the message is shown in the form and returned.
    pub fn generate_swarm(&mut self, spec: SwarmSpec) -> Result<(), String> {
        self.settings.swarm = spec;
        let result = match spec.build() {
            Ok(s) => {
                let source = format!("swarm (seed {})", spec.seed);
                self.load_scenario(s, &source)
            }
            Err(e) => Err(format!(
                "the swarm was not generated; the current run is unchanged.\n{e}"
            )),
        };
        match &result {
            Ok(()) => {
                self.origin = crate::link::Base::Swarm(spec);
                self.swarm_error = None;
                self.swarm_form = false;
                self.set_playing(true);
            }
            Err(msg) => self.swarm_error = Some(msg.clone()),
        }
        result
    }

    /// Run a preset by name, or a swarm written `swarm:N[:model[:graph[:L[:seed]]]]` (see
    /// [`SwarmSpec::parse_short`]), e.g. `swarm:1000:auv:geo`.
    pub fn load_named(&mut self, name: &str) -> Result<(), String> {
        if name.starts_with("swarm:") {
            match SwarmSpec::parse_short(name) {
                Ok(spec) => self.generate_swarm(spec),
                Err(e) => {
                    let msg = format!("{name}: {e}");
                    self.error = Some(msg.clone());
                    Err(msg)
                }
            }
        } else {
            self.load_preset(name)
        }
    }

    /// Whether the "Swarm…" form is open.
    pub fn swarm_form_open(&self) -> bool {
        self.swarm_form
    }

    /// Restart at t = 0 with the current (edited) gains, topology and dt.
    pub fn reset(&mut self) {
        let s = self.run.sim().scenario().clone();
        match Run::new(&s, HISTORY_BYTES) {
            Ok(run) => {
                self.install_run(run, false);
                self.error = None;
            }
            Err(r) => self.error = Some(theme::plain(&format!("could not restart: {r}"))),
        }
    }

    /// Replace the run (reset, new dt, or another scenario when `scenario_changed`): drop the
    /// scrub position, the stepper's backlog and the pending topology edits, recompute the checks,
    /// and restart Compare mode's variants from the new run (or take the new scenario's own
    /// `[[variants]]`); a variant that no longer applies is dropped and named in the notice.
    pub(super) fn install_run(&mut self, run: Run, scenario_changed: bool) {
        self.run = run;
        self.scrub = None;
        self.stopped = None;
        self.stepper.reset();
        self.topo = TopologyEditor::new(&self.run);
        self.check_dirty = true;
        self.plot_cache.clear();
        let dropped = self.compare.rebuild(&mut self.run, scenario_changed);
        if !dropped.is_empty() {
            self.notice = Some(theme::plain(&dropped.join("; ")));
        } else if scenario_changed {
            self.notice = None;
        }
        if scenario_changed && self.compare.is_active() {
            self.settings.plots.tab = plots::PlotTab::Compare;
        }
    }

    pub(super) fn set_dt(&mut self, dt: f64) {
        let mut s = self.run.sim().scenario().clone();
        s.integration.dt_secs = dt;
        match Run::new(&s, HISTORY_BYTES) {
            Ok(run) => {
                self.notice = Some(format!("dt = {dt} s: the run restarted at t = 0"));
                self.install_run(run, false);
            }
            Err(r) => self.error = Some(theme::plain(&format!("dt = {dt} s was refused:\n{r}"))),
        }
    }
}
