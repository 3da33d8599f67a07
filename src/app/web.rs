//! The browser entry point: runs [`ContainmentApp`] on the page's canvas and tells the page how it is doing.
//!
//! `index.html` loads the wasm-bindgen glue, whose `main()` calls [`start`]. eframe's `WebRunner` then drives
//! the app wrapped in [`WebShell`], which after every frame writes a plain JS object to `window.__containment`
//! (sim time, playing, fps, real-time factor, digest, rendering backend …) so end-to-end tests read state
//! instead of guessing from pixels. A panic replaces the loading/crash area's text with the panic message,
//! so a failure is never a frozen canvas. [`download`] saves bytes through a Blob link (CSV, scenarios,
//! figures, pictures); [`video_start`]/[`video_stop`] drive the WebM recorder of `web/loader.js`.

use std::collections::VecDeque;

use wasm_bindgen::prelude::*;

use super::ContainmentApp;

/// Id of the `<canvas>` in `index.html` that eframe draws on.
const CANVAS_ID: &str = "the_canvas_id";
/// Id of the loading text, replaced by the crash message on failure.
const LOADING_ID: &str = "loading_text";
/// Name of the `window` property that holds the latest status object.
const STATUS_KEY: &str = "__containment";
/// How far back the shell's own fps estimate looks [ms].
const FPS_WINDOW_MS: f64 = 3000.0;

/// Start the app on the canvas `the_canvas_id`; on failure, show why in the page.
pub fn start() {
    // Logs go to the browser console; warnings and errors are what the e2e test watches for.
    if let Err(e) = eframe::WebLogger::init(log::LevelFilter::Info) {
        web_sys::console::warn_1(&format!("containment: logger already set: {e}").into());
    }

    // WebRunner::new installs eframe's panic hook (console.error + summary); ours wraps it to also show the
    // message in the page, so it must be installed after.
    let runner = eframe::WebRunner::new();
    install_panic_display();

    let web_options = eframe::WebOptions {
        // The 3D view is depth tested (Depth24Plus in its pipeline).
        depth_buffer: 24,
        // eframe's default wgpu setup on the web asks for BROWSER_WEBGPU | GL: WebGPU where the browser
        // offers an adapter, WebGL2 otherwise, with no code of ours choosing.
        ..Default::default()
    };

    wasm_bindgen_futures::spawn_local(async move {
        let canvas = match find_canvas() {
            Ok(canvas) => canvas,
            Err(msg) => {
                show_crash(&msg);
                return;
            }
        };
        let result = runner
            .start(
                canvas,
                web_options,
                Box::new(|cc| Ok(Box::new(WebShell::new(cc, ContainmentApp::new(cc))))),
            )
            .await;
        match result {
            Ok(()) => remove_loading_text(),
            Err(e) => {
                let msg = format!("the app could not start: {}", js_error_text(&e));
                log::error!("{msg}");
                show_crash(&msg);
            }
        }
    });
}

/// The value of `key` in the page address's query (`index.html?preset=paper-vs-baselines`).
pub fn query_param(key: &str) -> Option<String> {
    let search = web_sys::window()?.location().search().ok()?;
    web_sys::UrlSearchParams::new_with_str(&search)
        .ok()?
        .get(key)
        .filter(|v| !v.is_empty())
}

/// The page address's fragment without `#` (`e=…` for a link), if it has one.
pub fn fragment() -> Option<String> {
    let hash = web_sys::window()?.location().hash().ok()?;
    let frag = hash.strip_prefix('#').unwrap_or(&hash);
    (!frag.is_empty()).then(|| frag.to_owned())
}

/// The page address without its fragment: what a copied link starts with.
pub fn page_address() -> Option<String> {
    let href = web_sys::window()?.location().href().ok()?;
    Some(href.split('#').next().unwrap_or_default().to_owned())
}

/// Make `#fragment` the page address's fragment as a new history entry (Back returns to the
/// previous experiment); no `hashchange` fires, so the app does not re-open what it wrote.
pub fn push_fragment(fragment: &str) {
    let Some(window) = web_sys::window() else {
        return;
    };
    let pushed = window
        .history()
        .and_then(|h| h.push_state_with_url(&JsValue::NULL, "", Some(&format!("#{fragment}"))));
    if let Err(e) = pushed {
        log::info!("could not update the page address: {}", js_error_text(&e));
    }
}

/// Back, Forward or an edited address change the fragment without any input egui sees, and a
/// paused app draws no frames: repaint on `hashchange`/`popstate`, so [`WebShell`] opens the new
/// experiment at once. The listener lives as long as the page.
fn wake_on_navigation(ctx: &egui::Context) {
    let Some(window) = web_sys::window() else {
        return;
    };
    let ctx = ctx.clone();
    let wake = Closure::<dyn Fn()>::new(move || ctx.request_repaint());
    for event in ["hashchange", "popstate"] {
        if let Err(e) =
            window.add_event_listener_with_callback(event, wake.as_ref().unchecked_ref())
        {
            log::info!("could not listen to {event}: {}", js_error_text(&e));
        }
    }
    wake.forget();
}

/// Offer `bytes` to the user as a file named `filename` (the browser's download prompt or folder).
///
/// # Errors
/// A message naming the DOM step that failed (no document, Blob or object URL refused).
pub fn download(filename: &str, bytes: &[u8]) -> Result<(), String> {
    let document = document().ok_or("download: no document")?;
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime_type_for(filename));
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options)
        .map_err(|e| format!("download: could not make a Blob: {}", js_error_text(&e)))?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(|e| {
        format!(
            "download: could not make an object URL: {}",
            js_error_text(&e)
        )
    })?;
    let result = (|| {
        let anchor: web_sys::HtmlAnchorElement = document
            .create_element("a")
            .map_err(|e| js_error_text(&e))?
            .dyn_into()
            .map_err(|_| "an <a> element is not an HtmlAnchorElement".to_owned())?;
        anchor.set_href(&url);
        anchor.set_download(filename);
        anchor
            .style()
            .set_property("display", "none")
            .map_err(|e| js_error_text(&e))?;
        let body = document.body().ok_or("no <body>")?;
        body.append_child(&anchor).map_err(|e| js_error_text(&e))?;
        anchor.click();
        anchor.remove();
        Ok::<(), String>(())
    })()
    .map_err(|e| format!("download: {e}"));
    // The click has handed the Blob to the browser's download machinery synchronously; the URL can go.
    if let Err(e) = web_sys::Url::revoke_object_url(&url) {
        log::warn!(
            "download: could not revoke the object URL: {}",
            js_error_text(&e)
        );
    }
    result
}

/// MIME type for a download, from its extension (browsers use it to pick the default application).
fn mime_type_for(filename: &str) -> &'static str {
    let ext = filename
        .rsplit_once('.')
        .map(|(_, ext)| ext.to_ascii_lowercase());
    match ext.as_deref() {
        Some("csv") => "text/csv",
        Some("json") => "application/json",
        Some("toml") => "application/toml",
        Some("svg") => "image/svg+xml",
        Some("png") => "image/png",
        Some("webm") => "video/webm",
        _ => "application/octet-stream",
    }
}

/// The app plus what the page needs to know about it: rendering backend and frame timing.
struct WebShell {
    app: ContainmentApp,
    /// "webgpu", "webgl2", or what wgpu reported if it is neither.
    backend: String,
    /// The adapter's name as the browser gives it (SwiftShader, ANGLE …).
    adapter: String,
    /// Frames drawn so far.
    frames: u64,
    /// `performance.now()` of the first frame [ms since navigation].
    first_frame_ms: Option<f64>,
    /// `performance.now()` of the first frame whose sim time was past 0 [ms since navigation].
    first_sim_advance_ms: Option<f64>,
    /// `performance.now()` of the frames of the last [`FPS_WINDOW_MS`], oldest first [ms], for the shell's own fps.
    recent_frame_ms: VecDeque<f64>,
    /// The page fragment as last written or opened: another one (Back, Forward, a pasted
    /// address) is opened as a link.
    known_fragment: Option<String>,
    /// When the page address last checked the experiment for changes [ms].
    last_link_check_ms: f64,
    /// Debounced change detection for the address.
    link_sync: super::share::LinkSync,
}

impl WebShell {
    fn new(cc: &eframe::CreationContext<'_>, app: ContainmentApp) -> Self {
        let (backend, adapter) = match cc.wgpu_render_state.as_ref() {
            Some(rs) => {
                let info = rs.adapter.get_info();
                let backend = match info.backend {
                    egui_wgpu::wgpu::Backend::BrowserWebGpu => "webgpu".to_owned(),
                    egui_wgpu::wgpu::Backend::Gl => "webgl2".to_owned(),
                    other => format!("{other:?}").to_lowercase(),
                };
                (backend, info.name)
            }
            None => ("none".to_owned(), String::new()),
        };
        log::info!("containment: rendering with {backend} ({adapter})");
        let mut app = app;
        if backend == "webgpu" {
            // Known issue: under WebGPU the offscreen picture's buffer mapping never reports back
            // (seen in headless Chromium), so the menu says so instead of waiting forever.
            app.block_pictures(Some(
                "The 3D-view picture is not available under WebGPU yet (its GPU read-back does not complete); the WebGL2 page (?backend flags) and the native app make it".into(),
            ));
        }
        wake_on_navigation(&cc.egui_ctx);
        EGUI_CTX.with(|c| *c.borrow_mut() = Some(cc.egui_ctx.clone()));
        Self {
            app,
            backend,
            adapter,
            frames: 0,
            first_frame_ms: None,
            first_sim_advance_ms: None,
            recent_frame_ms: VecDeque::new(),
            known_fragment: fragment(),
            last_link_check_ms: f64::NEG_INFINITY,
            link_sync: super::share::LinkSync::default(),
        }
    }

    /// Keep the page address and the experiment in step: open a fragment the user navigated to
    /// (Back/Forward), and, twice a second, push the experiment's fragment once it changed.
    /// Returns whether another experiment was opened.
    fn sync_address(&mut self, now_ms: f64) -> bool {
        let current = fragment();
        if current != self.known_fragment {
            self.known_fragment = current.clone();
            let opened = match &current {
                Some(f) if crate::link::looks_like_link(f) => self.app.open_link(f),
                // Back to the page without an experiment: the start-up scenario.
                _ => self
                    .app
                    .load_named(&query_param("preset").unwrap_or_else(|| "paper".to_owned())),
            };
            if let Err(e) = opened {
                log::info!("containment: {e}");
            }
            self.link_sync = super::share::LinkSync::default();
            return true;
        }
        if now_ms - self.last_link_check_ms < 500.0 {
            return false;
        }
        self.last_link_check_ms = now_ms;
        if let Some(f) = self.app.link_change(&mut self.link_sync, now_ms / 1000.0) {
            push_fragment(&f);
            self.known_fragment = Some(f);
        }
        false
    }

    /// Frames per second over the last [`FPS_WINDOW_MS`], as the page sees them (0 before two frames).
    fn shell_fps(&self) -> f64 {
        match (self.recent_frame_ms.front(), self.recent_frame_ms.back()) {
            (Some(first), Some(last)) if last > first => {
                (self.recent_frame_ms.len() - 1) as f64 * 1000.0 / (last - first)
            }
            _ => 0.0,
        }
    }

    /// The longest gap between two frames of the last [`FPS_WINDOW_MS`] [ms] (0 before two frames).
    fn max_frame_gap_ms(&self) -> f64 {
        self.recent_frame_ms
            .iter()
            .zip(self.recent_frame_ms.iter().skip(1))
            .map(|(a, b)| b - a)
            .fold(0.0, f64::max)
    }

    /// Write the status object to `window.__containment` (its fields are listed in `web/e2e.mjs`).
    fn publish(&mut self, now_ms: f64) {
        let app = app_status_json(&self.app);
        if self.first_sim_advance_ms.is_none()
            && app
                .get("sim_time_secs")
                .and_then(|t| t.as_f64())
                .is_some_and(|t| t > 0.0)
        {
            self.first_sim_advance_ms = Some(now_ms);
        }
        let mut status = serde_json::json!({
            "backend": self.backend,
            "adapter": self.adapter,
            "frames": self.frames,
            "first_frame_ms": self.first_frame_ms,
            "first_sim_advance_ms": self.first_sim_advance_ms,
            "shell_fps": self.shell_fps(),
            "max_frame_gap_ms": self.max_frame_gap_ms(),
        });
        if let (Some(obj), serde_json::Value::Object(app)) = (status.as_object_mut(), app) {
            obj.extend(app);
        }
        let Some(window) = web_sys::window() else {
            return;
        };
        // JSON.parse gives the page a plain object (no wasm handles that could dangle).
        match js_sys::JSON::parse(&status.to_string()) {
            Ok(value) => {
                if let Err(e) = js_sys::Reflect::set(&window, &STATUS_KEY.into(), &value) {
                    log::warn!("could not publish the status: {}", js_error_text(&e));
                }
            }
            Err(e) => log::warn!("could not publish the status: {}", js_error_text(&e)),
        }
    }
}

/// The app's [`super::AppStatus`] as JSON fields; the page sees its field names as they are (`sim_time_secs`,
/// `playing`, `real_time_factor`, `fps`, `followers`, `last_error`, `digest`, …), which `web/e2e.mjs` reads.
fn app_status_json(app: &ContainmentApp) -> serde_json::Value {
    serde_json::to_value(app.status()).unwrap_or_else(|e| {
        log::warn!("could not serialise the app status: {e}");
        serde_json::Value::Null
    })
}

impl eframe::App for WebShell {
    fn logic(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
        self.app.logic(ctx, frame);
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        for what in EXPORT_REQUESTS.with(|q| std::mem::take(&mut *q.borrow_mut())) {
            self.app.export(ui.ctx(), what);
        }
        self.app.ui(ui, frame);
        let now_ms = now_ms();
        self.frames += 1;
        self.first_frame_ms.get_or_insert(now_ms);
        self.recent_frame_ms.push_back(now_ms);
        // Keep at least two timestamps so that a frame rate below 1 / window still reads as a number.
        while self.recent_frame_ms.len() > 2
            && self
                .recent_frame_ms
                .front()
                .is_some_and(|&t| now_ms - t > FPS_WINDOW_MS)
        {
            self.recent_frame_ms.pop_front();
        }
        if self.sync_address(now_ms) {
            // Another experiment was opened after this frame's stepping: run it from the next.
            ui.ctx().request_repaint();
        } else if self.link_sync.waiting() {
            // A paused app draws no frames by itself: come back to write the settled change.
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(600));
        }
        self.publish(now_ms);
    }

    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(&mut self.app)
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.app.save(storage);
    }

    fn on_exit(&mut self) {
        self.app.on_exit();
    }

    fn auto_save_interval(&self) -> std::time::Duration {
        self.app.auto_save_interval()
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        self.app.clear_color(visuals)
    }

    fn persist_egui_memory(&self) -> bool {
        self.app.persist_egui_memory()
    }

    fn raw_input_hook(&mut self, ctx: &egui::Context, raw_input: &mut egui::RawInput) {
        self.app.raw_input_hook(ctx, raw_input);
    }
}

/// Wrap the current panic hook (eframe's) so a panic also shows its message in the page.
fn install_panic_display() {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        previous(info);
        show_crash(&format!("the app has crashed: {info}"));
    }));
}

/// Put `message` into the loading/crash area, make it visible and hide the dead canvas.
fn show_crash(message: &str) {
    web_sys::console::error_1(&format!("containment: {message}").into());
    let Some(document) = document() else { return };
    if let Some(canvas) = document
        .get_element_by_id(CANVAS_ID)
        .and_then(|e| e.dyn_into::<web_sys::HtmlElement>().ok())
    {
        // A canvas that no longer updates would look like a working app.
        canvas.style().set_property("display", "none").ok();
    }
    let area = match document.get_element_by_id(LOADING_ID) {
        Some(area) => area,
        // The loading text is removed once the app runs: recreate the area for a later panic.
        None => {
            let Ok(area) = document.create_element("div") else {
                return;
            };
            area.set_id(LOADING_ID);
            if let Some(body) = document.body() {
                body.append_child(&area).ok();
            }
            area
        }
    };
    area.set_class_name("crashed");
    area.set_text_content(None);
    let heading = document.create_element("p").ok();
    let detail = document.create_element("pre").ok();
    if let (Some(heading), Some(detail)) = (heading, detail) {
        heading.set_text_content(Some(
            "The app has crashed. The message below is also in the developer console.",
        ));
        detail.set_text_content(Some(message));
        area.append_child(&heading).ok();
        area.append_child(&detail).ok();
    } else {
        area.set_text_content(Some(message));
    }
}

/// Remove the loading text once eframe runs.
fn remove_loading_text() {
    if let Some(el) = document().and_then(|d| d.get_element_by_id(LOADING_ID)) {
        el.remove();
    }
}

/// The page's canvas, or a message saying what is missing.
fn find_canvas() -> Result<web_sys::HtmlCanvasElement, String> {
    document()
        .ok_or("no document")?
        .get_element_by_id(CANVAS_ID)
        .ok_or_else(|| format!("the page has no element with id {CANVAS_ID:?}"))?
        .dyn_into::<web_sys::HtmlCanvasElement>()
        .map_err(|_| format!("the element {CANVAS_ID:?} is not a <canvas>"))
}

fn document() -> Option<web_sys::Document> {
    web_sys::window()?.document()
}

/// `performance.now()` [ms since navigation], 0 if the page has no performance clock.
fn now_ms() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or(0.0, |p| p.now())
}

/// A JS error or value as readable text.
fn js_error_text(value: &JsValue) -> String {
    if let Some(err) = value.dyn_ref::<js_sys::Error>() {
        return String::from(err.message());
    }
    value.as_string().unwrap_or_else(|| format!("{value:?}"))
}

/// Run the scenario `name` (a preset, or `swarm-auv-N` / `swarm-di-N`) as `containment run` does, to `secs`
/// (its own horizon when `undefined`), and return its [`crate::digest::RunDigest`] as a plain object
/// (`scenario`, `steps`, `sim_time_secs`, `state_digest`, `csv_fnv1a`, `csv_bytes`, `error`). The e2e test
/// compares it with the native CLI's digests. It blocks the page for the length of the run.
///
/// # Errors
/// An unknown name, an invalid horizon (the validation message) or a CSV failure, as a JS string.
#[wasm_bindgen]
pub fn containment_run_digest(name: &str, secs: Option<f64>) -> Result<JsValue, JsValue> {
    let scenario = named_scenario(name)?;
    let digest = crate::digest::run_digest(&scenario, secs)?;
    to_js_object(&digest)
}

/// [`containment_run_digest`] to exactly `steps` RK4 steps, to compare with the app paused at `step_index`.
///
/// # Errors
/// As [`containment_run_digest`].
#[wasm_bindgen]
pub fn containment_run_digest_steps(name: &str, steps: u32) -> Result<JsValue, JsValue> {
    let scenario = named_scenario(name)?;
    let digest = crate::digest::run_digest_steps(&scenario, u64::from(steps))?;
    to_js_object(&digest)
}

/// Time `steps` bare [`crate::sim::Simulation::step`]s (no recording) of a generated swarm of `followers`
/// plants (`model`: `auv` or `di`) at dt = 1 ms with `performance.now()`, twice: cold (straight after
/// 5 warm-up steps, mostly V8's baseline code) and warm (after stepping on for [`BENCH_WARM_UP_SECS`],
/// by when V8 has compiled the hot functions with its optimising tier, as in an app that has run
/// for a few seconds). Returns `{model, followers, steps, dt_secs, wall_secs,
/// follower_steps_per_sec, ns_per_follower_step, real_time_factor}` of the warm run, with `cold:
/// {wall_secs, ns_per_follower_step, real_time_factor}` and `warm_up_steps`; the numbers are
/// measurements, for a report, not for assertions.
///
/// # Errors
/// An unknown model, zero followers or steps, no performance clock, or a diverged step.
#[wasm_bindgen]
pub fn containment_bench(model: &str, followers: u32, steps: u32) -> Result<JsValue, JsValue> {
    const DT_SECS: f64 = 0.001;
    const WARM_UP_STEPS: u32 = 5;
    let swarm_model = crate::digest::swarm_model(model).ok_or_else(|| {
        format!("containment_bench: unknown model {model:?} (use \"auv\" or \"di\")")
    })?;
    if followers == 0 || steps == 0 {
        return Err("containment_bench: followers and steps must be at least 1".into());
    }
    let mut scenario =
        crate::sim::presets::swarm(followers as usize, swarm_model, crate::digest::SWARM_SEED);
    scenario.integration.dt_secs = DT_SECS;
    let mut sim = crate::sim::Simulation::new(&scenario)
        .map_err(|r| format!("containment_bench: invalid swarm:\n{r}"))?;
    let performance = web_sys::window()
        .and_then(|w| w.performance())
        .ok_or("containment_bench: the page has no performance clock")?;
    let step = |sim: &mut crate::sim::Simulation| {
        sim.step()
            .map_err(|e| format!("containment_bench: step {} failed: {e}", sim.step_index()))
    };
    let timed = |sim: &mut crate::sim::Simulation| -> Result<f64, String> {
        let start_ms = performance.now();
        for _ in 0..steps {
            step(sim)?;
        }
        Ok((performance.now() - start_ms) / 1000.0)
    };
    for _ in 0..WARM_UP_STEPS {
        step(&mut sim)?;
    }
    let cold_secs = timed(&mut sim)?;
    // Step on until the optimising tier has had its time (bounded in steps for a slow page).
    let warm_up_start_ms = performance.now();
    let mut warm_up_steps = 0u32;
    while performance.now() - warm_up_start_ms < BENCH_WARM_UP_SECS * 1000.0
        && warm_up_steps < 50 * steps
    {
        step(&mut sim)?;
        warm_up_steps += 1;
    }
    let wall_secs = timed(&mut sim)?;
    let follower_steps = f64::from(followers) * f64::from(steps);
    // A clock coarser than the run reads 0: report infinity rather than divide by zero silently.
    let per_sec = |x: f64, secs: f64| {
        if secs > 0.0 { x / secs } else { f64::INFINITY }
    };
    let report = serde_json::json!({
        "model": model,
        "followers": followers,
        "steps": steps,
        "dt_secs": DT_SECS,
        "wall_secs": wall_secs,
        "follower_steps_per_sec": per_sec(follower_steps, wall_secs),
        "ns_per_follower_step": wall_secs * 1e9 / follower_steps,
        "real_time_factor": per_sec(f64::from(steps) * DT_SECS, wall_secs),
        "warm_up_steps": WARM_UP_STEPS + steps + warm_up_steps,
        "cold": {
            "wall_secs": cold_secs,
            "ns_per_follower_step": cold_secs * 1e9 / follower_steps,
            "real_time_factor": per_sec(f64::from(steps) * DT_SECS, cold_secs),
        },
    });
    to_js_object(&report)
}

/// Wall time [`containment_bench`] steps on between its cold and its warm measurement: V8 compiles
/// hot wasm functions with its optimising tier in the background, and on this 2-core machine the
/// bare stepping of 1,000 AUVs ran 1.5-1.7x faster once it had (node 20: 934-976 ns per
/// follower-step in the baseline tier, 564-611 with `--no-liftoff`, `web/wasm-bench.mjs`).
const BENCH_WARM_UP_SECS: f64 = 2.0;

fn named_scenario(name: &str) -> Result<crate::sim::Scenario, String> {
    crate::digest::named_scenario(name).ok_or_else(|| {
        format!(
            "no scenario named {name:?}: use a preset ({}) or swarm-auv-N / swarm-di-N",
            crate::sim::presets::names().join(", ")
        )
    })
}

/// A serialisable value as a plain JS object (through JSON, so no wasm handles reach the page).
fn to_js_object(value: &impl serde::Serialize) -> Result<JsValue, JsValue> {
    let text = serde_json::to_string(value).map_err(|e| format!("could not serialise: {e}"))?;
    js_sys::JSON::parse(&text)
}

/// Name of the `window` property holding the WebM recorder helper (`web/loader.js`).
const VIDEO_KEY: &str = "__containment_video";

/// The recorder helper's method `name`, bound to the helper.
fn video_method(name: &str) -> Result<(JsValue, js_sys::Function), String> {
    let window = web_sys::window().ok_or("video: no window")?;
    let helper = js_sys::Reflect::get(&window, &VIDEO_KEY.into())
        .ok()
        .filter(|h| h.is_object())
        .ok_or("video: the page has no recorder (web/loader.js sets window.__containment_video)")?;
    let f = js_sys::Reflect::get(&helper, &name.into())
        .ok()
        .and_then(|f| f.dyn_into::<js_sys::Function>().ok())
        .ok_or_else(|| format!("video: the recorder has no {name}()"))?;
    Ok((helper, f))
}

/// Start recording the canvas region `[x, y, width, height]` [canvas px] as WebM.
///
/// # Errors
/// No recorder in the page, or the browser refused (no MediaRecorder, no WebM).
pub fn video_start(rect_px: [f32; 4]) -> Result<(), String> {
    let (helper, start) = video_method("start")?;
    let args = js_sys::Array::new();
    for v in rect_px {
        args.push(&JsValue::from_f64(f64::from(v)));
    }
    start
        .apply(&helper, &args)
        .map(|_| ())
        .map_err(|e| format!("video: {}", js_error_text(&e)))
}

/// Stop the recorder; once the browser hands over the WebM, it is offered as `name` (through
/// `tx`, so the download goes through the files layer), or the failure is reported.
pub fn video_stop(
    ctx: &egui::Context,
    name: String,
    tx: std::sync::mpsc::Sender<super::files::FileEvent>,
) {
    use super::files::FileEvent;
    let ctx = ctx.clone();
    let promise = video_method("stop").and_then(|(helper, stop)| {
        stop.call0(&helper)
            .map_err(|e| format!("video: {}", js_error_text(&e)))?
            .dyn_into::<js_sys::Promise>()
            .map_err(|_| "video: stop() did not return a Promise".to_owned())
    });
    wasm_bindgen_futures::spawn_local(async move {
        let bytes = async {
            let blob = wasm_bindgen_futures::JsFuture::from(promise?)
                .await
                .map_err(|e| format!("video: {}", js_error_text(&e)))?
                .dyn_into::<web_sys::Blob>()
                .map_err(|_| "video: the recorder did not give a Blob".to_owned())?;
            let buffer = wasm_bindgen_futures::JsFuture::from(blob.array_buffer())
                .await
                .map_err(|e| format!("video: reading the WebM: {}", js_error_text(&e)))?;
            Ok::<Vec<u8>, String>(js_sys::Uint8Array::new(&buffer).to_vec())
        }
        .await;
        let ev = match bytes {
            Ok(bytes) if bytes.is_empty() => {
                FileEvent::Failed("video: the recording is empty (no frame was captured)".into())
            }
            Ok(bytes) => FileEvent::Save { name, bytes },
            Err(e) => FileEvent::Failed(e),
        };
        let _ = tx.send(ev);
        ctx.request_repaint();
    });
}

thread_local! {
    /// Exports asked for by the page ([`containment_export`]), made at the start of the next frame.
    static EXPORT_REQUESTS: std::cell::RefCell<Vec<super::exports::Export>> =
        const { std::cell::RefCell::new(Vec::new()) };
    /// The app's egui context, so a request from the page wakes a paused (idle) app.
    static EGUI_CTX: std::cell::RefCell<Option<egui::Context>> =
        const { std::cell::RefCell::new(None) };
}

/// Do what the Export menu entry `what` does on the next frame (`figures`, `fig2_top` …
/// `fig5_effort`, `csv-window`, `csv-all`, `scenario`, `picture`, `video-start`, `video-stop`); the
/// result arrives as a download. For the e2e test, which cannot click inside the canvas menus reliably.
///
/// # Errors
/// An unknown name.
#[wasm_bindgen]
pub fn containment_export(what: &str) -> Result<(), JsValue> {
    let export = super::exports::Export::parse(what).ok_or_else(|| {
        format!("containment_export: unknown export {what:?} (figures, fig2_top, fig3_front, fig4_errors, fig5_effort, csv-window, csv-all, scenario, picture, video-start, video-stop)")
    })?;
    EXPORT_REQUESTS.with(|q| q.borrow_mut().push(export));
    EGUI_CTX.with(|c| {
        if let Some(ctx) = c.borrow().as_ref() {
            ctx.request_repaint();
        }
    });
    Ok(())
}

/// Run the scenario `name` as `containment run NAME --t-end SECS` does (its own horizon when
/// `undefined`) and return Figs. 2–5 as SVG text, `{fig2_top, fig3_front, fig4_errors, fig5_effort}`:
/// the e2e test compares them with the native CLI's files byte for byte. Blocks the page for the run.
///
/// # Errors
/// An unknown name, an invalid scenario or a figure that could not be drawn.
#[wasm_bindgen]
pub fn containment_figures(name: &str, secs: Option<f64>) -> Result<JsValue, JsValue> {
    let scenario = named_scenario(name)?;
    let (run, _diverged) = crate::digest::run_like_cli(&scenario, secs)?;
    let mut out = serde_json::Map::new();
    for (stem, svg) in crate::figures::render_run(&run) {
        let svg = svg.map_err(|e| format!("containment_figures: {stem}: {e:#}"))?;
        out.insert(stem.to_owned(), serde_json::Value::String(svg));
    }
    to_js_object(&out)
}
