//! The interactive visualiser: an eframe app, native and in the browser.
//!
//! [`ContainmentApp`] owns one [`Run`] (plus Compare mode's variants, [`compare`]) and drives it
//! at a fixed dt ([`stepper`]); each frame it builds a plain [`scene::Scene3d`] ([`build`]) for
//! the 3D view, and draws (in `panels`) the run controls, the live gain panel ([`gains`]), the
//! graph editor ([`topology`]), the vehicle panel ([`vehicle`]), the plots ([`plots`]) and the history scrubber. Colours come from
//! [`theme`]. Files go through [`files`]; the Export menu (figures, CSV, pictures, video) is [`exports`]. The UI is a
//! function of `&mut self` and an `egui::Ui` ([`ContainmentApp::ui_root`]), so headless tests
//! drive exactly what a window shows.

pub mod build;
pub mod compare;
pub mod equations;
pub mod exports;
pub mod files;
pub mod gains;
pub mod learn;
mod load;
mod panels;
pub mod plots;
pub mod scene;
pub mod share;
mod status;
pub mod stepper;
pub mod sweep;
pub mod theme;
pub mod topology;
pub mod vehicle;
pub mod view3d;
#[cfg(target_arch = "wasm32")]
pub mod web;
pub mod widgets;

/// Start the web app on the page's canvas (see [`web`]).
#[cfg(target_arch = "wasm32")]
pub use web::start as start_web;

use crate::sim::check::{self, CheckReport};
use crate::sim::presets::SwarmSpec;
use crate::sim::{Run, Scenario, SimError, presets};
use files::{FileEvent, Files};
use plots::PlotSettings;
use serde::{Deserialize, Serialize};
pub use status::{AppStatus, SweepStatus, VariantStatus};
use stepper::{Speed, Stepper};
use topology::TopologyEditor;
use view3d::View3d;

/// History budget of the app's run [bytes]: the core's default natively, less in a browser tab.
#[cfg(not(target_arch = "wasm32"))]
pub const HISTORY_BYTES: usize = crate::sim::run::DEFAULT_HISTORY_BYTES;
/// History budget of the app's run [bytes]: the core's default natively, less in a browser tab.
#[cfg(target_arch = "wasm32")]
pub const HISTORY_BYTES: usize = 64 << 20;

/// Followers above which L_B's eigenvalues (a dense O(F³) solve) are not computed in the UI.
pub const EIGEN_UI_LIMIT: usize = 500;
/// Above this many followers the flat view draws followers as one mesh, without rings.
const FLAT_SHAPES_LIMIT: usize = 300;
/// Followers drawn in the plots by default.
const DEFAULT_PLOTTED: usize = 10;
/// Step sizes offered [s].
const DT_CHOICES: [f64; 7] = [0.0001, 0.0002, 0.0005, 0.001, 0.002, 0.005, 0.01];

/// UI settings kept between sessions (eframe persistence).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct UiSettings {
    /// Dark theme.
    pub dark: bool,
    /// Simulation speed.
    pub speed: Speed,
    /// Plot tab, window and hull-distance kind.
    pub plots: PlotSettings,
    /// Left panel shown.
    pub side_panel: bool,
    /// The 3D view's camera and toggles.
    pub view3d: View3d,
    /// The side panel's tab.
    pub side_tab: SideTab,
    /// The last swarm asked for in the "Swarm…" form.
    pub swarm: SwarmSpec,
}

/// Tabs of the side panel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SideTab {
    /// Live gains and Theorem 1's conditions.
    Gains,
    /// The graph editor, L_B's eigenvalues and W.
    Topology,
    /// Description, assumed statements and the paper's assumptions.
    Scenario,
    /// Compare mode: variants run beside the scenario, and the live comparison table.
    Compare,
    /// A grid sweep over one or two fields, as a heatmap.
    Sweep,
    /// The followers' plants (AUV parameters, current, actuator), edited by re-simulating.
    Vehicle,
    /// One follower's eqs. (3)–(9) (or its baseline law) written out with the current numbers.
    Equations,
    /// The guided tour of the paper ([`learn`]).
    Learn,
}

impl Default for UiSettings {
    fn default() -> Self {
        Self {
            dark: true,
            speed: Speed::Factor(1.0),
            plots: PlotSettings::default(),
            side_panel: true,
            view3d: View3d::default(),
            side_tab: SideTab::Gains,
            swarm: SwarmSpec::default(),
        }
    }
}

/// FNV-1a over the little-endian bit patterns of `values`.
pub fn state_digest(values: &[f64]) -> u64 {
    crate::digest::state_digest(values)
}

/// The eframe application.
pub struct ContainmentApp {
    run: Run,
    /// The scenario as loaded (before live edits), for "reload".
    original: Scenario,
    /// Where the scenario came from ("preset paper", a file name).
    source: String,
    settings: UiSettings,
    stepper: Stepper,
    playing: bool,
    /// The history instant being looked at; `None`: live.
    scrub: Option<f64>,
    topo: TopologyEditor,
    gain_target: gains::Target,
    gain_error: Option<String>,
    check: Option<CheckReport>,
    check_dirty: bool,
    plot_followers: Vec<usize>,
    /// The error banner (a bad file, a diverged run).
    error: Option<String>,
    /// A short informational message (saved, loaded).
    notice: Option<String>,
    files: Files,
    /// Frame intervals (fps, worst and mean of the last frames).
    frames: stepper::FrameMeter,
    applied_theme: Option<bool>,
    /// The "Swarm…" form is open.
    swarm_form: bool,
    /// Why the last swarm was not generated, shown in the form.
    swarm_error: Option<String>,
    /// Swarm-wide plot quantiles, memoised per recorded sample.
    plot_cache: plots::PlotCache,
    /// Native: where to write the status JSON once a second (`CONTAINMENT_STATUS_FILE`).
    #[cfg(not(target_arch = "wasm32"))]
    status_file: Option<(std::path::PathBuf, f64)>,
    /// Compare mode (off while it has no variant).
    compare: compare::CompareMode,
    /// Why the run stopped, if it did (the comparison table's base row).
    stopped: Option<SimError>,
    /// The Sweep tab: its form, the current sweep and its rows.
    sweep: sweep::SweepPanel,
    /// The Vehicle tab's target and draft.
    vehicle: vehicle::VehiclePanel,
    /// What a link of the current scenario starts from: the preset, swarm or scenario loaded.
    origin: crate::link::Base,
    /// A link's time still to be reached: stepping at full speed until then, then paused.
    seek: Option<f64>,
    /// The "Open link…" window.
    link_form: share::OpenLinkForm,
    /// `?ui=minimal` (embedding): only the 3D view, the play button and the plots.
    minimal: bool,
    /// The last link copied (tests and the status read it; the clipboard may be unavailable).
    last_link: Option<String>,
    /// The Equations tab's follower and coordinate.
    equations: equations::EquationsPanel,
    /// The Learn tour: its step and the view's highlight.
    learn: learn::Tour,
    /// The Export menu's picture and video state.
    exports: exports::Exports,
    /// The last frame had a wgpu renderer (the 3D view can be captured).
    gpu: bool,
}

impl ContainmentApp {
    /// Create the app (called once by eframe): restores the UI settings, sets up the 3D view's
    /// GPU resources when there is a wgpu render state, and starts the `paper` preset running.
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        let settings: UiSettings = cc
            .storage
            .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
            .unwrap_or_default();
        if let Some(rs) = cc.wgpu_render_state.as_ref() {
            view3d::install(rs, 1);
        }
        let mut app = Self::new_headless();
        app.settings = settings;
        #[cfg(not(target_arch = "wasm32"))]
        {
            // CONTAINMENT_PRESET=swarm:1000:auv (or a preset name) starts on that scenario;
            // CONTAINMENT_STATUS_FILE=path writes the status JSON there once a second.
            if let Ok(name) = std::env::var("CONTAINMENT_PRESET")
                && let Err(e) = app.load_named(&name)
            {
                log::error!("CONTAINMENT_PRESET={name}: {e}");
                app.error = Some(theme::plain(&format!(
                    "CONTAINMENT_PRESET={name}: {e} (the paper preset runs instead)"
                )));
            }
            app.status_file = std::env::var_os("CONTAINMENT_STATUS_FILE")
                .map(|p| (std::path::PathBuf::from(p), f64::NEG_INFINITY));
            // CONTAINMENT_UI=minimal shows what an embedded page shows (`?ui=minimal` on the web).
            app.minimal = std::env::var("CONTAINMENT_UI").is_ok_and(|v| v == "minimal");
            // CONTAINMENT_SPEED=max (or a factor such as 2) starts at that speed.
            if let Ok(v) = std::env::var("CONTAINMENT_SPEED") {
                app.set_speed_from(&format!("CONTAINMENT_SPEED={v}"), &v);
            }
            // CONTAINMENT_SWEEP=run opens the Sweep tab and starts its default sweep.
            if std::env::var("CONTAINMENT_SWEEP").is_ok_and(|v| v == "run") {
                app.settings.side_tab = SideTab::Sweep;
                app.start_sweep();
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            // index.html?preset=NAME (a preset, or swarm:N:…) starts on that scenario.
            if let Some(name) = web::query_param("preset")
                && let Err(e) = app.load_named(&name)
            {
                log::warn!("?preset={name}: {e}");
                app.error = Some(theme::plain(&format!(
                    "?preset={name}: {e} (the paper preset runs instead)"
                )));
            }
            // index.html#e=… (a whole-experiment link) opens that experiment; a damaged one
            // says so in the banner and the start-up scenario runs.
            if let Some(frag) = web::fragment().filter(|f| crate::link::looks_like_link(f))
                && let Err(e) = app.open_link(&frag)
            {
                log::info!("containment: {e}");
            }
            // index.html?ui=minimal (embedding): the 3D view, the play button and the plots.
            app.minimal = web::query_param("ui").as_deref() == Some("minimal");
            // index.html?speed=max (or a factor such as 2) starts at that speed.
            if let Some(v) = web::query_param("speed") {
                app.set_speed_from(&format!("?speed={v}"), &v);
            }
            // index.html?sweep=run opens the Sweep tab and starts its default sweep.
            if web::query_param("sweep").as_deref() == Some("run") {
                app.settings.side_tab = SideTab::Sweep;
                app.start_sweep();
            }
        }
        theme::install_fonts(&cc.egui_ctx);
        theme::apply(&cc.egui_ctx, app.settings.dark);
        app.applied_theme = Some(app.settings.dark);
        app
    }

    /// The app without an eframe creation context (tests, tools): default settings, the `paper`
    /// preset, playing.
    pub fn new_headless() -> Self {
        // The presets are built in and covered by tests; fall back along the menu just in case.
        let (name, scenario, run) = presets::PRESETS
            .iter()
            .find_map(|p| {
                let s = (p.build)();
                Run::new(&s, HISTORY_BYTES).ok().map(|r| (p.name, s, r))
            })
            .unwrap_or_else(|| unreachable!("no built-in preset is a valid scenario"));
        let mut app = Self::with_run(scenario, run, format!("preset {name}"));
        app.origin = crate::link::Base::Preset(name.to_owned());
        app
    }

    /// The app running `scenario` (paused or not as [`Self::new_headless`]); the report says why
    /// an invalid scenario was refused.
    pub fn from_scenario(scenario: Scenario) -> Result<Self, crate::sim::Report> {
        let run = Run::new(&scenario, HISTORY_BYTES)?;
        let source = format!("scenario {}", scenario.name);
        Ok(Self::with_run(scenario, run, source))
    }

    fn with_run(scenario: Scenario, run: Run, source: String) -> Self {
        let nf = run.sim().num_followers();
        Self {
            origin: crate::link::Base::Scenario(Box::new(scenario.clone())),
            seek: None,
            link_form: share::OpenLinkForm::default(),
            minimal: false,
            last_link: None,
            exports: exports::Exports::default(),
            gpu: false,
            topo: TopologyEditor::new(&run),
            run,
            original: scenario,
            source,
            settings: UiSettings::default(),
            stepper: Stepper::default(),
            playing: true,
            scrub: None,
            gain_target: None,
            gain_error: None,
            check: None,
            check_dirty: true,
            plot_followers: (0..nf.min(DEFAULT_PLOTTED)).collect(),
            error: None,
            notice: None,
            files: Files::default(),
            frames: stepper::FrameMeter::default(),
            applied_theme: None,
            swarm_form: false,
            swarm_error: None,
            plot_cache: plots::PlotCache::default(),
            #[cfg(not(target_arch = "wasm32"))]
            status_file: None,
            compare: compare::CompareMode::default(),
            stopped: None,
            sweep: sweep::SweepPanel::default(),
            vehicle: vehicle::VehiclePanel::default(),
            equations: equations::EquationsPanel::default(),
            learn: learn::Tour::default(),
        }
    }

    /// The run being shown.
    pub fn run(&self) -> &Run {
        &self.run
    }

    /// The run, mutably (tests; edits should go through the panels).
    pub fn run_mut(&mut self) -> &mut Run {
        &mut self.run
    }

    /// The graph editor (its pending edge list and the last edit's status).
    pub fn topology_editor(&self) -> &TopologyEditor {
        &self.topo
    }

    /// Whether the simulation is advancing.
    pub fn playing(&self) -> bool {
        self.playing
    }

    /// Play or pause.
    pub fn set_playing(&mut self, playing: bool) {
        self.playing = playing;
        self.stepper.clear_debt();
    }

    /// The Play/Pause button and Space: pause a live run, or play — and after looking back in the
    /// history, playing continues from the present.
    pub fn toggle_play(&mut self) {
        if self.scrub.is_some() {
            self.scrub = None;
            self.set_playing(true);
        } else {
            self.set_playing(!self.playing);
        }
    }

    /// The error banner's text, if one is shown.
    pub fn error_text(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// The persisted UI settings.
    pub fn settings(&self) -> &UiSettings {
        &self.settings
    }

    /// The persisted UI settings, mutably.
    pub fn settings_mut(&mut self) -> &mut UiSettings {
        &mut self.settings
    }

    /// Compare mode's state.
    pub fn compare(&self) -> &compare::CompareMode {
        &self.compare
    }

    /// The Sweep tab's state.
    pub fn sweep_panel(&self) -> &sweep::SweepPanel {
        &self.sweep
    }

    /// The Equations tab's follower and coordinate.
    pub fn equations_panel(&self) -> &equations::EquationsPanel {
        &self.equations
    }

    /// The Sweep tab's state, mutably (its form; tests).
    pub fn sweep_panel_mut(&mut self) -> &mut sweep::SweepPanel {
        &mut self.sweep
    }

    /// Compare mode's state, mutably (its form; tests).
    pub fn compare_mut(&mut self) -> &mut compare::CompareMode {
        &mut self.compare
    }

    /// Go back to the recorded instant at or before `t_secs` and continue from there with the
    /// current gains and topology, every Compare-mode variant too (the "↺ Re-simulate from here"
    /// button). False if there is no such instant.
    pub fn resimulate_from(&mut self, t_secs: f64) -> bool {
        // Runs with delayed channels resume only at keyframes (every power-of-two number of
        // samples): go back to the earliest instant any row lands on until all rows agree, which
        // the powers of two make happen within a few rounds.
        let mut target = t_secs;
        for _ in 0..16 {
            if !self.run.rewind_to(target) {
                return false;
            }
            let base_t = self.run.sim().time_secs();
            let earliest = self.compare.rewound(&mut self.run, base_t);
            if earliest >= base_t {
                break;
            }
            target = earliest;
        }
        self.stopped = None;
        // Later instants will be recorded again with other values.
        self.plot_cache.clear();
        self.scrub = None;
        true
    }

    /// Add a Compare-mode variant of the running scenario (what the Compare tab's form does);
    /// on refusal nothing changes and the reason is returned and shown.
    pub fn add_variant(&mut self, spec: crate::sim::scenario::VariantSpec) -> Result<(), String> {
        let r = self.compare.add(&mut self.run, spec);
        self.compare.error = r.as_ref().err().cloned();
        r
    }

    fn handle_file_events(&mut self, ctx: &egui::Context) {
        self.files.take_dropped(ctx);
        for ev in self.files.poll() {
            match ev {
                FileEvent::Opened { name, text } => {
                    let _ = self.load_scenario_text(&name, &text);
                }
                FileEvent::Saved(msg) => self.notice = Some(msg),
                FileEvent::Failed(msg) => self.error = Some(msg),
                #[cfg(not(target_arch = "wasm32"))]
                FileEvent::FramesFolder(dir) => self.frames_folder_chosen(dir),
                #[cfg(target_arch = "wasm32")]
                FileEvent::Save { name, bytes } => self.files.save(ctx, name, bytes),
            }
        }
    }

    fn refresh_check(&mut self) {
        if !self.check_dirty {
            return;
        }
        self.check_dirty = false;
        self.check = (self.run.sim().num_followers() <= EIGEN_UI_LIMIT)
            .then(|| check::check(self.run.sim().scenario()));
    }

    /// The per-frame work outside drawing, for a frame that took `real_dt` seconds: the fps
    /// meter, stepping the run by the fixed-timestep accumulator (recording history as it goes)
    /// and the checks. [`Self::ui_root`] calls it once per frame; headless tools (the long-run
    /// memory test) call it directly.
    pub fn step_frame(&mut self, real_dt: f64) {
        self.frames.record(real_dt);
        self.advance(real_dt);
        self.refresh_check();
        self.sweep.poll(real_dt);
    }

    /// Advance the simulation for one frame of `real_dt` seconds.
    fn advance(&mut self, real_dt: f64) {
        let start = web_time::Instant::now();
        let elapsed = || start.elapsed().as_secs_f64();
        if self.seek.is_some() {
            self.stepper.idle(real_dt);
            self.advance_seek(&elapsed);
            return;
        }
        // Variants just added run from t = 0 up to the scenario's time first; it waits for them.
        let level = !self.compare.is_active() || self.compare.catch_up(&self.run, elapsed);
        if !self.playing || self.scrub.is_some() || !level {
            self.stepper.idle(real_dt);
            return;
        }
        let speed = self.settings.speed;
        let (stepper, run) = (&mut self.stepper, &mut self.run);
        let out = if self.compare.is_active() {
            let mut both = self.compare.lockstep(run);
            stepper::on_stepping_threads(|| stepper.advance(&mut both, real_dt, speed, elapsed))
        } else {
            stepper::on_stepping_threads(|| stepper.advance(run, real_dt, speed, elapsed))
        };
        if let Some(e) = out.error {
            self.stopped_with(e);
        }
    }

    /// One step of the run (and of every variant, in Compare mode): the ⇥ Step button.
    pub fn step_once(&mut self) {
        let r = if self.compare.is_active() {
            stepper::Steps::step(&mut self.compare.lockstep(&mut self.run))
        } else {
            self.run.step()
        };
        if let Err(e) = r {
            self.stopped_with(e);
        }
    }

    /// The speed from a start-up setting (`source` names it in the banner if it is not one).
    fn set_speed_from(&mut self, source: &str, text: &str) {
        match Speed::parse(text) {
            Ok(speed) => self.settings.speed = speed,
            Err(e) => {
                log::error!("{source}: {e}");
                self.error = Some(theme::plain(&format!(
                    "{source}: {e} (the saved speed is kept)"
                )));
            }
        }
    }

    fn stopped_with(&mut self, e: SimError) {
        self.playing = false;
        self.error = Some(theme::plain(&format!("The run stopped: {e}")));
        self.stopped = Some(e);
    }

    /// The whole UI into `ui` (the window's root). `gpu`: a wgpu render state is available for the
    /// 3D view; without one a flat top view drawn by egui stands in for it.
    pub fn ui_root(&mut self, ui: &mut egui::Ui, gpu: bool) {
        let real_dt = f64::from(ui.input(|i| i.unstable_dt));
        self.gpu = gpu;
        if self.applied_theme.is_none() {
            theme::install_fonts(ui.ctx());
        }
        if self.applied_theme != Some(self.settings.dark) {
            theme::apply(ui.ctx(), self.settings.dark);
            self.applied_theme = Some(self.settings.dark);
        }
        self.handle_file_events(ui.ctx());
        self.step_frame(real_dt);
        if ui.input(|i| i.key_pressed(egui::Key::Space)) && !ui.ctx().egui_wants_keyboard_input() {
            self.toggle_play();
        }

        if self.minimal {
            egui::Panel::top("top_bar").show(ui, |ui| self.minimal_bar(ui));
        } else {
            egui::Panel::top("top_bar").show(ui, |ui| self.top_bar(ui));
            egui::Panel::bottom("scrubber").show(ui, |ui| self.scrubber(ui));
        }
        if self.settings.side_panel && !self.minimal {
            egui::Panel::left("side_panel")
                .resizable(true)
                .default_size(380.0)
                .size_range(260.0..=700.0)
                .show(ui, |ui| self.side_panel(ui));
        }
        egui::CentralPanel::default().show(ui, |ui| {
            let h = ui.available_height();
            egui::Panel::bottom("plots_panel")
                .resizable(true)
                .default_size((h * 0.5).max(260.0))
                .size_range(240.0..=(h - 150.0).max(250.0))
                .show(ui, |ui| {
                    // Fill the panel: a panel shrinks to what its content used last frame.
                    ui.set_min_size(ui.available_size());
                    self.plots(ui);
                });
            self.view(ui, gpu);
        });
        self.swarm_window(ui.ctx());
        self.open_link_window(ui.ctx());
        self.poll_exports(ui.ctx());

        if self.playing && self.scrub.is_none() || self.sweep.running() || self.seek.is_some() {
            ui.ctx().request_repaint();
        }
    }
}

impl ContainmentApp {
    /// Native: write the status JSON to `CONTAINMENT_STATUS_FILE` at most once a second (the
    /// E2E script reads fps and real-time factor from it).
    #[cfg(not(target_arch = "wasm32"))]
    fn write_status_file(&mut self, now_secs: f64) {
        let Some((path, last)) = self.status_file.as_mut() else {
            return;
        };
        if now_secs - *last < 1.0 {
            return;
        }
        *last = now_secs;
        let path = path.clone();
        match serde_json::to_string(&self.status()) {
            Ok(json) => {
                let tmp = path.with_extension("tmp");
                // Write then rename, so a reader never sees half a file.
                if let Err(e) =
                    std::fs::write(&tmp, json).and_then(|()| std::fs::rename(&tmp, &path))
                {
                    log::warn!("status file {}: {e}", path.display());
                    self.status_file = None;
                }
            }
            Err(e) => log::warn!("status JSON: {e}"),
        }
    }
}

impl eframe::App for ContainmentApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let gpu = frame.wgpu_render_state().is_some();
        self.ui_root(ui, gpu);
        #[cfg(not(target_arch = "wasm32"))]
        self.write_status_file(ui.input(|i| i.time));
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.settings);
    }
}

/// Start the native app, on the experiment of `open` (a link, as `containment --open`) if given:
/// a link that cannot be opened says why in the banner and the paper preset runs.
#[cfg(not(target_arch = "wasm32"))]
pub fn run_native(open: Option<String>) -> eframe::Result<()> {
    let options = eframe::NativeOptions {
        depth_buffer: 24,
        viewport: egui::ViewportBuilder::default()
            .with_title("containment — robust containment control")
            .with_inner_size([1400.0, 900.0])
            .with_min_inner_size([900.0, 600.0]),
        ..Default::default()
    };
    eframe::run_native(
        "containment",
        options,
        Box::new(move |cc| {
            let mut app = ContainmentApp::new(cc);
            if let Some(link) = open.as_deref()
                && let Err(e) = app.open_link(link)
            {
                log::error!("--open: {e}");
            }
            Ok(Box::new(app))
        }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordinals_read_as_english() {
        // The trail note says "every 2nd follower", not "every 2th".
        let got: Vec<String> = [1, 2, 3, 4, 11, 12, 13, 21, 22, 101, 111]
            .map(panels::ordinal)
            .to_vec();
        assert_eq!(
            got,
            [
                "1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "22nd", "101st",
                "111th"
            ]
        );
    }

    #[test]
    fn digest_is_fnv1a_of_the_bits() {
        // Known FNV-1a values: the empty input is the offset basis; equal states give equal digests,
        // and -0.0 differs from 0.0 (bits, not values).
        assert_eq!(state_digest(&[]), 0xcbf2_9ce4_8422_2325);
        assert_eq!(state_digest(&[1.0, 2.0]), state_digest(&[1.0, 2.0]));
        assert_ne!(state_digest(&[0.0]), state_digest(&[-0.0]));
    }

    #[test]
    fn a_bad_scenario_keeps_the_run() {
        // Malformed text and an invalid scenario both leave the run as it was, with a message.
        let mut app = ContainmentApp::new_headless();
        app.set_playing(false);
        app.run_mut().step().expect("steps");
        let before = app.status();
        assert!(
            app.load_scenario_text("bad.toml", "name = \"x\"\ndim = [")
                .is_err()
        );
        let mut s = presets::get("demo-2d").expect("preset");
        s.followers[0].q0 = vec![1.0];
        let err = app.load_scenario(s, "short.toml").expect_err("invalid");
        assert!(err.contains("followers[0].q0"), "{err}");
        let after = app.status();
        assert_eq!(
            (before.scenario, before.sim_time_secs, before.digest),
            (after.scenario, after.sim_time_secs, after.digest)
        );
        assert!(app.error_text().is_some());
    }
}
