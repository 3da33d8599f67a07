//! The Export menu, all made on the client: the paper's Figs. 2–5 of the recorded run as SVG (the
//! core's [`crate::figures`], so the CLI's bytes for the same run), the trajectory CSV of the plots'
//! time window or of the whole history ([`crate::export`]), the scenario file with live edits, a
//! picture of the 3D view rendered offscreen at twice its pixel size (PNG, [`super::view3d::capture`])
//! and a video: in the browser a WebM of the 3D view's part of the canvas (MediaRecorder, through
//! the small helper in `web/loader.js`), natively a PNG frame sequence into a chosen folder.
//! Everything leaves through [`super::files`] (a dialog natively, a download on the web).

use super::ContainmentApp;
use super::view3d::Image;

/// Scale of the 3D-view picture against the view's pixels.
pub const PICTURE_SCALE: u32 = 2;

/// One thing the Export menu makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Export {
    /// Figs. 2–5 as four SVG files.
    Figures,
    /// One figure, by its index in [`crate::figures::FIGURE_STEMS`].
    Figure(usize),
    /// trajectory.csv's rows inside the plots' time window.
    CsvWindow,
    /// trajectory.csv of the whole recorded history.
    CsvAll,
    /// The scenario file with every live edit (TOML).
    Scenario,
    /// The 3D view at [`PICTURE_SCALE`] × its pixel size (PNG).
    Picture,
    /// Start the video (web: WebM; native: PNG frames into a folder).
    VideoStart,
    /// Stop the video and save it (web) or close the frame sequence (native).
    VideoStop,
}

impl Export {
    /// The export named `name` as the browser API spells it (`figures`, `fig2_top`…,
    /// `csv-window`, `csv-all`, `scenario`, `picture`, `video-start`, `video-stop`).
    pub fn parse(name: &str) -> Option<Self> {
        if let Some(k) = crate::figures::FIGURE_STEMS.iter().position(|s| *s == name) {
            return Some(Self::Figure(k));
        }
        Some(match name {
            "figures" => Self::Figures,
            "csv-window" => Self::CsvWindow,
            "csv-all" => Self::CsvAll,
            "scenario" => Self::Scenario,
            "picture" => Self::Picture,
            "video-start" => Self::VideoStart,
            "video-stop" => Self::VideoStop,
            _ => return None,
        })
    }
}

/// What a picture being rendered is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Purpose {
    /// The PNG export.
    Png,
    /// The next frame of the native frame sequence.
    #[cfg(not(target_arch = "wasm32"))]
    Frame,
}

/// The export state kept between frames: a picture under way, a recording.
#[derive(Default)]
pub struct Exports {
    /// Why pictures of the 3D view are refused on this renderer, if they are.
    picture_blocked: Option<String>,
    /// Why the picture being rendered was asked for.
    picture: Option<Purpose>,
    /// The PNG export was asked for while a frame of the sequence was being rendered.
    png_queued: bool,
    /// Native: the PNG frames being written.
    #[cfg(not(target_arch = "wasm32"))]
    frames: Option<frames::FrameSink>,
    /// Native: the folder dialog for the frames is open.
    #[cfg(not(target_arch = "wasm32"))]
    frames_folder_asked: bool,
    /// Web: the MediaRecorder runs.
    #[cfg(target_arch = "wasm32")]
    webm: bool,
}

impl Exports {
    /// A video is being recorded.
    pub fn recording(&self) -> bool {
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.frames.is_some() || self.frames_folder_asked
        }
        #[cfg(target_arch = "wasm32")]
        {
            self.webm
        }
    }
}

impl ContainmentApp {
    /// Make `what` and hand it to the files layer (what the Export menu's entries do).
    pub fn export(&mut self, ctx: &egui::Context, what: Export) {
        let name = self.run.sim().scenario().name.clone();
        match what {
            Export::Figures | Export::Figure(_) => {
                let mut files = Vec::new();
                for (k, (stem, svg)) in crate::figures::render_run(&self.run)
                    .into_iter()
                    .enumerate()
                {
                    if what != Export::Figures && what != Export::Figure(k) {
                        continue;
                    }
                    match svg {
                        Ok(svg) => files.push((format!("{name}-{stem}.svg"), svg.into_bytes())),
                        Err(e) => self.error = Some(format!("{stem}: {e:#}")),
                    }
                }
                if what == Export::Figures {
                    self.files.save_all(ctx, "figures (SVG)", files);
                } else if let Some((file, bytes)) = files.pop() {
                    self.files.save(ctx, file, bytes);
                }
            }
            Export::CsvWindow => match self.visible_window() {
                Some((t_lo, t_hi)) => {
                    let csv = crate::export::csv_string_window(&self.run, t_lo, t_hi);
                    self.files.save(
                        ctx,
                        format!("{name}-trajectory-{t_lo:.2}-{t_hi:.2}s.csv"),
                        csv.into_bytes(),
                    );
                }
                None => self.notice = Some("nothing recorded yet".into()),
            },
            Export::CsvAll => {
                let csv = crate::export::csv_string(&self.run);
                self.files
                    .save(ctx, format!("{name}-trajectory.csv"), csv.into_bytes());
            }
            Export::Scenario => {
                let toml = self.run.sim().scenario().to_toml();
                self.files
                    .save(ctx, format!("{name}.toml"), toml.into_bytes());
            }
            Export::Picture => self.ask_picture(Purpose::Png),
            Export::VideoStart => self.start_video(ctx),
            Export::VideoStop => self.stop_video(ctx),
        }
    }

    /// The plots' time window `(t_lo, t_hi)` [s] as they show it now (`None` before any sample).
    pub fn visible_window(&self) -> Option<(f64, f64)> {
        let samples = self.run.recorder().samples();
        let (first, last) = (samples.first()?, samples.last()?);
        let t_marker = self.scrub.unwrap_or_else(|| self.run.sim().time_secs());
        Some(super::plots::time_range(
            self.settings.plots.window,
            first.t_secs,
            last.t_secs,
            t_marker,
            self.scrub.is_some(),
        ))
    }

    /// Headless tests: saved files are kept in memory ([`Self::take_saved_files`]).
    pub fn keep_files_in_memory(&mut self) {
        self.files.keep_in_memory();
    }

    /// The files saved since the last call while [`Self::keep_files_in_memory`] is on.
    pub fn take_saved_files(&mut self) -> Vec<(String, Vec<u8>)> {
        self.files.take_kept()
    }

    /// The export state (recording or not).
    pub fn exports(&self) -> &Exports {
        &self.exports
    }

    /// Refuse pictures of the 3D view with `reason` (the web shell does so under WebGPU, where the
    /// read-back does not complete yet), or allow them again.
    pub fn block_pictures(&mut self, reason: Option<String>) {
        self.exports.picture_blocked = reason;
    }

    fn ask_picture(&mut self, purpose: Purpose) {
        if let Some(reason) = self.exports.picture_blocked.clone() {
            self.error = Some(reason);
            return;
        }
        if !self.gpu {
            self.error = Some(
                "No picture of the 3D view: this window has no GPU renderer (the flat view stands in for it)"
                    .into(),
            );
            return;
        }
        if self.exports.picture.is_some() {
            // A frame of the sequence is under way: the PNG follows it.
            self.exports.png_queued |= purpose == Purpose::Png;
            return;
        }
        let scale = match purpose {
            Purpose::Png => PICTURE_SCALE,
            #[cfg(not(target_arch = "wasm32"))]
            Purpose::Frame => 1,
        };
        if self.settings.view3d.request_picture(scale) {
            self.exports.picture = Some(purpose);
        }
    }

    /// Once per frame, after the view is drawn: collect a finished picture and save it (PNG) or
    /// hand it to the frame writer, and keep the frame sequence going.
    pub(super) fn poll_exports(&mut self, ctx: &egui::Context) {
        if let Some(result) = self.settings.view3d.take_picture() {
            let purpose = self.exports.picture.take();
            match (purpose, result) {
                (_, Err(e)) => self.error = Some(e),
                (Some(Purpose::Png) | None, Ok(image)) => self.save_picture(ctx, &image),
                #[cfg(not(target_arch = "wasm32"))]
                (Some(Purpose::Frame), Ok(image)) => {
                    if let Some(sink) = self.exports.frames.as_mut() {
                        sink.push(image);
                    }
                }
            }
        }
        if self.exports.picture.is_none() && self.exports.png_queued {
            self.exports.png_queued = false;
            self.ask_picture(Purpose::Png);
        }
        #[cfg(not(target_arch = "wasm32"))]
        if self.exports.picture.is_none() && self.exports.frames.is_some() {
            self.ask_picture(Purpose::Frame);
            ctx.request_repaint();
        }
    }

    fn save_picture(&mut self, ctx: &egui::Context, image: &Image) {
        match image.to_png() {
            Ok(png) => {
                let name = format!(
                    "{}-3d-view-{}x{}.png",
                    self.run.sim().scenario().name,
                    image.width,
                    image.height
                );
                self.files.save(ctx, name, png);
            }
            Err(e) => self.error = Some(e),
        }
    }

    fn start_video(&mut self, ctx: &egui::Context) {
        if self.exports.recording() {
            return;
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            if !self.gpu {
                self.error =
                    Some("No video of the 3D view: this window has no GPU renderer".into());
                return;
            }
            self.exports.frames_folder_asked = true;
            self.files.pick_frames_folder(ctx);
        }
        #[cfg(target_arch = "wasm32")]
        {
            let _ = ctx;
            let Some(rect) = self.settings.view3d.rect_px() else {
                self.error = Some("No video: the 3D view is not on screen".into());
                return;
            };
            match super::web::video_start(rect) {
                Ok(()) => {
                    self.exports.webm = true;
                    self.notice = Some("recording the 3D view (WebM)…".into());
                }
                Err(e) => self.error = Some(e),
            }
        }
    }

    fn stop_video(&mut self, ctx: &egui::Context) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let _ = ctx;
            self.exports.frames_folder_asked = false;
            if let Some(sink) = self.exports.frames.take() {
                match sink.finish() {
                    Ok(msg) => self.notice = Some(msg),
                    Err(e) => self.error = Some(e),
                }
            }
        }
        #[cfg(target_arch = "wasm32")]
        if std::mem::take(&mut self.exports.webm) {
            let name = format!("{}-3d-view.webm", self.run.sim().scenario().name);
            super::web::video_stop(ctx, name, self.files.sender());
            self.notice = Some("saving the video…".into());
        }
    }

    /// Native: the folder for the frame sequence was chosen; start writing into it.
    #[cfg(not(target_arch = "wasm32"))]
    pub(super) fn frames_folder_chosen(&mut self, dir: std::path::PathBuf) {
        if !std::mem::take(&mut self.exports.frames_folder_asked) {
            return;
        }
        match frames::FrameSink::start(dir) {
            Ok(sink) => {
                self.notice = Some(format!(
                    "recording the 3D view as PNG frames into {}…",
                    sink.dir().display()
                ));
                self.exports.frames = Some(sink);
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// The Export menu's entries.
    pub(super) fn export_menu(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let mut chosen = None;
        ui.label(egui::RichText::new("Figures of the recorded run (SVG)").strong());
        if ui
            .button("Figs. 2–5 (four SVG files)…")
            .on_hover_text(
                "The paper's figures as `containment run` draws them for this run: top and front views, e₁, effort",
            )
            .clicked()
        {
            chosen = Some(Export::Figures);
        }
        ui.menu_button("One figure", |ui| {
            for (k, (stem, label)) in crate::figures::FIGURE_STEMS
                .iter()
                .zip([
                    "Fig. 2: top view",
                    "Fig. 3: front view",
                    "Fig. 4: containment errors e₁",
                    "Fig. 5: control effort",
                ])
                .enumerate()
            {
                if ui.button(format!("{label} ({stem}.svg)…")).clicked() {
                    chosen = Some(Export::Figure(k));
                }
            }
        });
        ui.separator();
        ui.label(egui::RichText::new("Data").strong());
        let window = self.visible_window();
        let window_label = match window {
            Some((a, b)) => format!("Trajectory CSV of the plots' window ({a:.2}–{b:.2} s)…"),
            None => "Trajectory CSV of the plots' window…".to_owned(),
        };
        if ui
            .add_enabled(window.is_some(), egui::Button::new(window_label))
            .on_hover_text(
                "The rows of trajectory.csv inside the time window the plots show, same columns",
            )
            .clicked()
        {
            chosen = Some(Export::CsvWindow);
        }
        if ui
            .button("Trajectory CSV of the whole history…")
            .on_hover_text("trajectory.csv as `containment run` writes it, for what is recorded")
            .clicked()
        {
            chosen = Some(Export::CsvAll);
        }
        if ui.button("Scenario file (with live edits)…").clicked() {
            chosen = Some(Export::Scenario);
        }
        ui.separator();
        ui.label(egui::RichText::new("3D view").strong());
        let blocked = self.exports.picture_blocked.clone();
        if ui
            .add_enabled(
                self.gpu && blocked.is_none(),
                egui::Button::new("Picture (PNG, 2× resolution)…"),
            )
            .on_hover_text(
                "The 3D view rendered offscreen at twice its pixel size; the text drawn over it (axis letters, buttons) is not included",
            )
            .on_disabled_hover_text(blocked.unwrap_or_else(|| "No GPU renderer in this window".into()))
            .clicked()
        {
            chosen = Some(Export::Picture);
        }
        #[cfg(not(target_arch = "wasm32"))]
        let (start, stop, hint) = (
            "Record video (PNG frames into a folder)…",
            "Stop recording the frames",
            "Natively the video is a numbered PNG sequence (frame_000000.png …), one per drawn frame; make a film with e.g. ffmpeg -framerate 30 -i frame_%06d.png out.mp4",
        );
        #[cfg(target_arch = "wasm32")]
        let (start, stop, hint) = (
            "Record video (WebM)",
            "Stop recording and save the WebM…",
            "A WebM of the 3D view's part of the page (MediaRecorder), with the buttons and text drawn over it",
        );
        if self.exports.recording() {
            if ui.button(stop).clicked() {
                chosen = Some(Export::VideoStop);
            }
        } else if ui
            .add_enabled(self.gpu, egui::Button::new(start))
            .on_hover_text(hint)
            .clicked()
        {
            chosen = Some(Export::VideoStart);
        }
        if let Some(what) = chosen {
            ui.close();
            self.export(&ctx, what);
        }
    }
}

/// Native: the PNG frame sequence, encoded and written on a worker thread.
#[cfg(not(target_arch = "wasm32"))]
mod frames {
    use super::Image;
    use std::path::{Path, PathBuf};
    use std::sync::mpsc::{SyncSender, TrySendError, sync_channel};

    /// Frames waiting for the writer; more are dropped (and counted) rather than stalling the UI.
    const QUEUE: usize = 4;

    /// An open frame sequence.
    pub struct FrameSink {
        dir: PathBuf,
        tx: Option<SyncSender<(u32, Image)>>,
        worker: Option<std::thread::JoinHandle<Result<u32, String>>>,
        next: u32,
        dropped: u32,
    }

    impl FrameSink {
        /// Start a writer into `dir`.
        pub fn start(dir: PathBuf) -> Result<Self, String> {
            let (tx, rx) = sync_channel::<(u32, Image)>(QUEUE);
            let out = dir.clone();
            let worker = std::thread::Builder::new()
                .name("png-frames".into())
                .spawn(move || {
                    let mut written = 0;
                    for (k, image) in rx {
                        let path = out.join(format!("frame_{k:06}.png"));
                        let png = image.to_png()?;
                        std::fs::write(&path, png)
                            .map_err(|e| format!("could not write {}: {e}", path.display()))?;
                        written += 1;
                    }
                    Ok(written)
                })
                .map_err(|e| format!("could not start the frame writer: {e}"))?;
            Ok(Self {
                dir,
                tx: Some(tx),
                worker: Some(worker),
                next: 0,
                dropped: 0,
            })
        }

        /// The folder written into.
        pub fn dir(&self) -> &Path {
            &self.dir
        }

        /// Queue the next frame (dropped when the writer is behind).
        pub fn push(&mut self, image: Image) {
            let Some(tx) = &self.tx else { return };
            match tx.try_send((self.next, image)) {
                Ok(()) => self.next += 1,
                Err(TrySendError::Full(_)) => self.dropped += 1,
                // The writer stopped on an error; `finish` reports it.
                Err(TrySendError::Disconnected(_)) => self.tx = None,
            }
        }

        /// Close the sequence and wait for the writer; the message says what was written.
        pub fn finish(mut self) -> Result<String, String> {
            self.tx = None;
            let written = match self.worker.take().map(std::thread::JoinHandle::join) {
                Some(Ok(r)) => r?,
                Some(Err(_)) => return Err("the frame writer panicked".into()),
                None => 0,
            };
            let dropped = if self.dropped > 0 {
                format!(
                    " ({} frames skipped while the writer was busy)",
                    self.dropped
                )
            } else {
                String::new()
            };
            Ok(format!(
                "wrote {written} PNG frames into {}{dropped}",
                self.dir.display()
            ))
        }
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::frames::FrameSink;
    use super::*;

    #[test]
    fn the_frame_sequence_writes_numbered_pngs_of_each_picture() {
        // Three pictures pushed into a sink come out as frame_000000.png … frame_000002.png, each a
        // PNG of the picture's size; finishing says how many were written.
        let dir = std::env::temp_dir().join(format!("containment-frames-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        let mut sink = FrameSink::start(dir.clone()).expect("writer");
        for k in 0..3u8 {
            let image = Image {
                width: 4,
                height: 2,
                rgba: vec![k; 4 * 2 * 4],
            };
            sink.push(image);
            // The queue holds a few frames; give the writer time so none is skipped.
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let msg = sink.finish().expect("written");
        assert!(msg.starts_with("wrote 3 PNG frames"), "{msg}");
        for k in 0..3 {
            let bytes = std::fs::read(dir.join(format!("frame_{k:06}.png"))).expect("frame");
            let info = png::Decoder::new(std::io::Cursor::new(bytes))
                .read_info()
                .expect("PNG")
                .info()
                .clone();
            assert_eq!((info.width, info.height), (4, 2));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
