//! Compare mode: up to [`MAX_VARIANTS`] variants of the running scenario (another law, other
//! gains: any `PATH=VALUE` edits) stepped in lockstep with it by the app's one fixed-step
//! [`Stepper`](super::stepper::Stepper). Each variant is a [`crate::compare::Variant`], the type
//! `containment compare` runs: an independent run of its own scenario, so a variant here reaches
//! bit for bit the state the CLI (or the scenario run alone) reaches. The running scenario is
//! the comparison's first row ("base"); its live gain and topology edits change it alone, and
//! ↺ Reset restarts every variant from the edited base.
//!
//! [`panel`] is the side tab (the variant list, the add form and the live table of the CLI's
//! comparison columns); [`plots`] overlays ‖E1‖, hull distance and effort per variant.

pub mod panel;
pub mod plots;

use super::build::{self, Instant3d};
use super::scene::Scene3d;
use super::stepper::Steps;
use crate::compare::{ComparisonRow, Tracker, Variant};
use crate::sim::scenario::VariantSpec;
use crate::sim::{Run, SimError};

/// Variants beside the running scenario at most (each is a whole run: memory and step time).
pub const MAX_VARIANTS: usize = 4;
/// History budget of each variant [bytes]: a quarter of the app's, so the comparison as a whole
/// stays within twice the single-run budget.
pub const VARIANT_HISTORY_BYTES: usize = super::HISTORY_BYTES / 4;
/// Real seconds per frame a lagging variant may spend catching up with the base.
const CATCH_UP_SECS: f64 = 0.02;

/// One variant in the app.
#[derive(Clone, Debug)]
pub struct Entry {
    /// Its edits of the base scenario.
    pub spec: VariantSpec,
    /// Its run and comparison columns.
    pub variant: Variant,
    /// Drawn in the 3D view and the plots.
    pub visible: bool,
}

/// The comparison's state (empty: Compare mode is off).
#[derive(Clone, Debug)]
pub struct CompareMode {
    entries: Vec<Entry>,
    /// The base's comparison columns, from `since_secs` on.
    base: Option<Tracker>,
    /// The base row's name.
    base_name: String,
    /// The base is drawn in the 3D view and the plots.
    pub base_visible: bool,
    /// The add-variant form.
    pub form: panel::Form,
    /// Why the last add was refused (shown under the form).
    pub error: Option<String>,
}

impl Default for CompareMode {
    fn default() -> Self {
        Self {
            entries: Vec::new(),
            base: None,
            base_name: "base".into(),
            base_visible: true,
            form: panel::Form::default(),
            error: None,
        }
    }
}

/// A run of the comparison as the plots and the 3D view see it.
pub struct Series<'a> {
    /// Row name.
    pub name: &'a str,
    /// Colour family.
    pub color: egui::Color32,
    /// The run.
    pub run: &'a Run,
}

impl CompareMode {
    /// Compare mode is on (at least one variant beside the base).
    pub fn is_active(&self) -> bool {
        !self.entries.is_empty()
    }

    /// The variants, in the order added.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The base row's name ("base", or the name of the scenario's variant without edits).
    pub fn base_name(&self) -> &str {
        &self.base_name
    }

    /// Add `spec` as a variant of the running scenario `base`. It starts at t = 0 and catches up
    /// with the base over the next frames. Refused (with the reason) past [`MAX_VARIANTS`], for a
    /// name already in use, for edits that do not apply or give an invalid scenario, and for a
    /// different dt (lockstep needs one dt).
    pub fn add(&mut self, base: &mut Run, spec: VariantSpec) -> Result<(), String> {
        if self.entries.len() >= MAX_VARIANTS {
            return Err(format!(
                "at most {MAX_VARIANTS} variants run beside the scenario; remove one first"
            ));
        }
        let name = spec.name.trim();
        if name.is_empty() {
            return Err("the variant has no name: type one in the name field".into());
        }
        if name == self.base_name || self.entries.iter().any(|e| e.variant.name == name) {
            return Err(format!(
                "a row is already named '{name}'; give the variant another name"
            ));
        }
        let variant = Variant::new(base.sim().scenario(), &spec, VARIANT_HISTORY_BYTES)
            .map_err(|e| super::theme::plain(&e.to_string()))?;
        let (dt, dt_base) = (variant.run.sim().dt_secs(), base.sim().dt_secs());
        if dt.to_bits() != dt_base.to_bits() {
            return Err(format!(
                "variant '{name}' sets integration.dt_secs = {dt} but the scenario steps at {dt_base} s; \
                 variants step in lockstep with it, so leave dt out of the edits (the dt menu changes it for all)"
            ));
        }
        if self.base.is_none() {
            self.base = Some(Tracker::new(
                base,
                base.sim().scenario().integration.t_end_secs,
            ));
        }
        self.entries.push(Entry {
            spec,
            variant,
            visible: true,
        });
        Ok(())
    }

    /// Remove variant `k`; removing the last one ends Compare mode.
    pub fn remove(&mut self, k: usize) {
        if k < self.entries.len() {
            self.entries.remove(k);
        }
        if self.entries.is_empty() {
            self.base = None;
        }
    }

    /// Show or hide variant `k` (it keeps running either way).
    pub fn set_visible(&mut self, k: usize, visible: bool) {
        if let Some(e) = self.entries.get_mut(k) {
            e.visible = visible;
        }
    }

    /// End Compare mode.
    pub fn clear(&mut self) {
        self.entries.clear();
        self.base = None;
        self.base_name = "base".into();
        self.base_visible = true;
    }

    /// After the base was replaced by a new run (reset, new dt, another scenario): rebuild every
    /// variant from its edits of the new base, at t = 0. If the new scenario lists `[[variants]]`
    /// (the `paper-vs-baselines` preset), those replace the current ones: the first without edits
    /// names the base row, the others (up to [`MAX_VARIANTS`]) become variants. Returns what was
    /// dropped, and why, for the notice line.
    pub fn rebuild(&mut self, base: &mut Run, scenario_changed: bool) -> Vec<String> {
        let listed = base.sim().scenario().variants.clone();
        let specs: Vec<VariantSpec> = if scenario_changed && !listed.is_empty() {
            self.base_name = listed
                .iter()
                .find(|v| v.set.is_empty())
                .map_or_else(|| "base".into(), |v| v.name.clone());
            listed.into_iter().filter(|v| !v.set.is_empty()).collect()
        } else {
            self.entries.iter().map(|e| e.spec.clone()).collect()
        };
        let hidden: Vec<String> = self
            .entries
            .iter()
            .filter(|e| !e.visible)
            .map(|e| e.variant.name.clone())
            .collect();
        self.entries.clear();
        self.base = None;
        let mut dropped = Vec::new();
        for spec in specs {
            let name = spec.name.clone();
            match self.add(base, spec) {
                Ok(()) => {
                    if let Some(e) = self.entries.last_mut() {
                        e.visible = !hidden.contains(&name);
                    }
                }
                Err(why) => dropped.push(format!("variant '{name}' dropped: {why}")),
            }
        }
        if self.entries.is_empty() {
            self.base_name = "base".into();
        }
        dropped
    }

    /// Spend up to a frame's catch-up budget stepping variants that are behind the base (just
    /// added). Returns whether every running variant has caught up.
    pub fn catch_up(&mut self, base: &Run, elapsed: impl Fn() -> f64) -> bool {
        let target = base.sim().step_index();
        let lagging =
            |e: &Entry| e.variant.error.is_none() && e.variant.run.sim().step_index() < target;
        while self.entries.iter().any(lagging) {
            if elapsed() >= CATCH_UP_SECS {
                return false;
            }
            for e in &mut self.entries {
                // A few hundred steps between clock reads keeps the check cheap.
                for _ in 0..256 {
                    if !lagging(e) {
                        break;
                    }
                    e.variant.step();
                }
            }
        }
        true
    }

    /// The variants that are still catching up, with their time.
    pub fn lagging(&self, base: &Run) -> Vec<(&str, f64)> {
        let target = base.sim().step_index();
        self.entries
            .iter()
            .filter(|e| e.variant.error.is_none() && e.variant.run.sim().step_index() < target)
            .map(|e| (e.variant.name.as_str(), e.variant.run.sim().time_secs()))
            .collect()
    }

    /// The base and the variants in lockstep, for the stepper.
    pub fn lockstep<'a>(&'a mut self, base: &'a mut Run) -> Lockstep<'a> {
        Lockstep { base, mode: self }
    }

    /// After the base went back to `t_secs` (re-simulate from here): every variant goes back too.
    /// Returns the earliest instant a variant went back to (a variant with delayed channels can
    /// only resume at its keyframes, so it may land before `t_secs`).
    pub fn rewound(&mut self, base: &mut Run, t_secs: f64) -> f64 {
        let t_end = base.sim().scenario().integration.t_end_secs;
        if let Some(tr) = self.base.as_mut() {
            tr.rewound(base, t_end);
        }
        let mut earliest = t_secs;
        for e in &mut self.entries {
            e.variant.rewind_to(t_secs);
            earliest = earliest.min(e.variant.run.sim().time_secs());
        }
        earliest
    }

    /// The rows of the comparison table: the base first, then each variant.
    pub fn rows(&self, base: &Run, base_error: Option<&SimError>) -> Vec<ComparisonRow> {
        let mut rows = Vec::with_capacity(self.entries.len() + 1);
        if let Some(tr) = &self.base {
            rows.push(tr.row(&self.base_name, base, base_error));
        }
        rows.extend(self.entries.iter().map(|e| e.variant.row()));
        rows
    }

    /// When the base's columns start (a base that ran before the first variant was added is
    /// tracked from that instant) [s].
    pub fn base_since_secs(&self) -> f64 {
        self.base.as_ref().map_or(0.0, Tracker::since_secs)
    }

    /// The visible runs (base first) with their colours, for the plots and the 3D view.
    pub fn series<'a>(&'a self, base: &'a Run) -> Vec<Series<'a>> {
        let mut out = Vec::new();
        if !self.is_active() {
            return out;
        }
        if self.base_visible {
            out.push(Series {
                name: &self.base_name,
                color: super::theme::variant(0),
                run: base,
            });
        }
        for (k, e) in self.entries.iter().enumerate() {
            if e.visible {
                out.push(Series {
                    name: &e.variant.name,
                    color: super::theme::variant(k + 1),
                    run: &e.variant.run,
                });
            }
        }
        out
    }
}

/// Follower `i`'s shade of a variant's colour: the family colour, lightened in five steps so
/// the followers of one variant stay apart while the variants stay apart by hue.
fn shade(family: egui::Color32, i: usize) -> [f32; 4] {
    let t = 0.45 * (i % 5) as f32 / 4.0;
    let mut c = super::theme::linear(family);
    for ch in c.iter_mut().take(3) {
        *ch += (1.0 - *ch) * t;
    }
    c
}

impl CompareMode {
    /// Put the variants into the 3D scene built for the base (`scrub`: the instant looked at):
    /// every follower in its variant's colour family; hidden rows are left out.
    pub fn add_to_scene(&self, scene: &mut Scene3d, scrub: Option<f64>) {
        if !self.is_active() {
            return;
        }
        if self.base_visible {
            let family = super::theme::variant(0);
            for (i, f) in scene.followers.iter_mut().enumerate() {
                f.color = shade(family, i);
            }
        } else {
            scene.followers.clear();
            scene.polylines.clear();
        }
        for (k, e) in self.entries.iter().enumerate().filter(|(_, e)| e.visible) {
            let run = &e.variant.run;
            let v = build::build_scene(run, &Instant3d::at(run, scrub));
            let family = super::theme::variant(k + 1);
            scene
                .followers
                .extend(v.followers.into_iter().enumerate().map(|(i, mut f)| {
                    f.color = shade(family, i);
                    f
                }));
            scene.polylines.extend(v.polylines);
        }
    }
}

/// The base and every running variant, one step each per [`Steps::step`].
pub struct Lockstep<'a> {
    base: &'a mut Run,
    mode: &'a mut CompareMode,
}

impl Steps for Lockstep<'_> {
    fn dt_secs(&self) -> f64 {
        self.base.sim().dt_secs()
    }

    fn step(&mut self) -> Result<(), SimError> {
        self.base.step()?;
        let t_end = self.base.sim().scenario().integration.t_end_secs;
        if let Some(tr) = self.mode.base.as_mut() {
            tr.observe(self.base, t_end);
        }
        let target = self.base.sim().step_index();
        for e in &mut self.mode.entries {
            if e.variant.run.sim().step_index() < target {
                e.variant.step();
            }
        }
        Ok(())
    }
}
