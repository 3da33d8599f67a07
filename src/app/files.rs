//! Opening and saving files without blocking the UI: natively a file dialog on a worker thread
//! (rfd), in the browser rfd's upload dialog and a download through `super::web::download`.
//! Results come back through a channel the app polls once per frame.

use std::sync::mpsc::{Receiver, Sender, channel};

/// Largest scenario file read [bytes]; anything bigger is refused with a message.
pub const MAX_SCENARIO_BYTES: usize = 16 << 20;

/// A dialog that "returns" faster than a person can cancel it never opened.
#[cfg(not(target_arch = "wasm32"))]
const NO_DIALOG_SECS: std::time::Duration = std::time::Duration::from_millis(150);
/// What to say then.
#[cfg(not(target_arch = "wasm32"))]
const NO_DIALOG: &str = "No file dialog opened: this desktop offers no xdg-desktop-portal (install xdg-desktop-portal-gtk or -kde). \
You can drop a scenario file on the window instead.";

/// A finished file operation.
#[derive(Debug)]
pub enum FileEvent {
    /// A scenario file was read.
    Opened {
        /// File name (for messages).
        name: String,
        /// Its text (not yet parsed).
        text: String,
    },
    /// A file was written or offered for download.
    Saved(String),
    /// Reading or writing failed; the message says why.
    Failed(String),
    /// Native: a folder was chosen for a PNG frame sequence ([`Files::pick_frames_folder`]).
    #[cfg(not(target_arch = "wasm32"))]
    FramesFolder(std::path::PathBuf),
    /// Web: bytes made asynchronously (the WebM video) to be offered as a download.
    #[cfg(target_arch = "wasm32")]
    Save {
        /// File name.
        name: String,
        /// Contents.
        bytes: Vec<u8>,
    },
}

/// The channel between dialogs and the app.
pub struct Files {
    tx: Sender<FileEvent>,
    rx: Receiver<FileEvent>,
    /// Tests: saved files are kept here (name, bytes) instead of asking for a path.
    kept: Option<Vec<(String, Vec<u8>)>>,
}

impl Default for Files {
    fn default() -> Self {
        let (tx, rx) = channel();
        Self { tx, rx, kept: None }
    }
}

fn decode(name: String, bytes: Vec<u8>) -> FileEvent {
    if bytes.len() > MAX_SCENARIO_BYTES {
        return FileEvent::Failed(format!(
            "{name} is {} MB; scenario files are at most {} MB",
            bytes.len() >> 20,
            MAX_SCENARIO_BYTES >> 20
        ));
    }
    match String::from_utf8(bytes) {
        Ok(text) => FileEvent::Opened { name, text },
        Err(_) => FileEvent::Failed(format!(
            "{name} is not UTF-8 text; a scenario is a TOML or JSON file"
        )),
    }
}

impl Files {
    /// Read the scenario files dropped on the window this frame; their contents arrive through
    /// [`Self::poll`] (at once natively, after an asynchronous read in the browser).
    pub fn take_dropped(&self, ctx: &egui::Context) {
        let files = ctx.input(|i| i.raw.dropped_files.clone());
        for f in files {
            let name = f.path().file_name().map_or_else(
                || "dropped file".to_owned(),
                |n| n.to_string_lossy().into_owned(),
            );
            #[cfg(not(target_arch = "wasm32"))]
            {
                let ev = match f.bytes() {
                    Ok(bytes) => decode(name, bytes),
                    Err(e) => FileEvent::Failed(format!("could not read {name}: {e}")),
                };
                let _ = self.tx.send(ev);
            }
            #[cfg(target_arch = "wasm32")]
            {
                let tx = self.tx.clone();
                let ctx = ctx.clone();
                wasm_bindgen_futures::spawn_local(async move {
                    let ev = match f.bytes_async().await {
                        Ok(bytes) => decode(name, bytes),
                        Err(e) => FileEvent::Failed(format!("could not read {name}: {e}")),
                    };
                    let _ = tx.send(ev);
                    ctx.request_repaint();
                });
            }
        }
    }

    /// Web: where asynchronous work sends its results ([`FileEvent::Save`], failures).
    #[cfg(target_arch = "wasm32")]
    pub fn sender(&self) -> Sender<FileEvent> {
        self.tx.clone()
    }

    /// Finished operations since the last call.
    pub fn poll(&self) -> Vec<FileEvent> {
        self.rx.try_iter().collect()
    }

    /// Ask the user for a scenario file (TOML or JSON).
    pub fn open_scenario(&self, ctx: &egui::Context) {
        let tx = self.tx.clone();
        let ctx = ctx.clone();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let spawned = std::thread::Builder::new()
                .name("open-dialog".into())
                .spawn(move || {
                    let asked = std::time::Instant::now();
                    let picked = rfd::FileDialog::new()
                        .set_title("Open scenario")
                        .add_filter("scenario (TOML, JSON)", &["toml", "json"])
                        .pick_file();
                    if picked.is_none() && asked.elapsed() < NO_DIALOG_SECS {
                        let _ = tx.send(FileEvent::Failed(NO_DIALOG.into()));
                        ctx.request_repaint();
                    }
                    if let Some(path) = picked {
                        let name = path.file_name().map_or_else(
                            || path.display().to_string(),
                            |n| n.to_string_lossy().into_owned(),
                        );
                        let ev = match std::fs::read(&path) {
                            Ok(bytes) => decode(name, bytes),
                            Err(e) => {
                                FileEvent::Failed(format!("could not read {}: {e}", path.display()))
                            }
                        };
                        let _ = tx.send(ev);
                        ctx.request_repaint();
                    }
                });
            if let Err(e) = spawned {
                let _ = self.tx.send(FileEvent::Failed(format!(
                    "could not open a file dialog: {e}"
                )));
            }
        }
        #[cfg(target_arch = "wasm32")]
        wasm_bindgen_futures::spawn_local(async move {
            let picked = rfd::AsyncFileDialog::new()
                .set_title("Open scenario")
                .add_filter("scenario (TOML, JSON)", &["toml", "json"])
                .pick_file()
                .await;
            if let Some(handle) = picked {
                let name = handle.file_name();
                let bytes = handle.read().await;
                let _ = tx.send(decode(name, bytes));
                ctx.request_repaint();
            }
        });
    }

    /// Headless tests: keep every saved file in memory (see [`Self::take_kept`]) instead of
    /// opening a dialog or starting a download.
    pub fn keep_in_memory(&mut self) {
        self.kept.get_or_insert_with(Vec::new);
    }

    /// The files saved since the last call while [`Self::keep_in_memory`] is on, in order.
    pub fn take_kept(&mut self) -> Vec<(String, Vec<u8>)> {
        self.kept.as_mut().map(std::mem::take).unwrap_or_default()
    }

    /// Save several files together: natively into a folder the user picks (each under its
    /// name), on the web as one download each. `what` names them in messages ("4 figures").
    pub fn save_all(&mut self, ctx: &egui::Context, what: &str, files: Vec<(String, Vec<u8>)>) {
        if let Some(kept) = self.kept.as_mut() {
            kept.extend(files);
            return;
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            let tx = self.tx.clone();
            let ctx = ctx.clone();
            let what = what.to_owned();
            let spawned = std::thread::Builder::new()
                .name("save-folder-dialog".into())
                .spawn(move || {
                    let asked = std::time::Instant::now();
                    let picked = rfd::FileDialog::new()
                        .set_title(format!("Folder for the {what}"))
                        .pick_folder();
                    if picked.is_none() && asked.elapsed() < NO_DIALOG_SECS {
                        let _ = tx.send(FileEvent::Failed(NO_DIALOG.into()));
                    }
                    if let Some(dir) = picked {
                        let written: Result<Vec<String>, String> = files
                            .iter()
                            .map(|(name, bytes)| {
                                let path = dir.join(name);
                                std::fs::write(&path, bytes)
                                    .map(|()| name.clone())
                                    .map_err(|e| format!("could not write {}: {e}", path.display()))
                            })
                            .collect();
                        let _ = tx.send(match written {
                            Ok(names) => FileEvent::Saved(format!(
                                "saved {} into {}",
                                names.join(", "),
                                dir.display()
                            )),
                            Err(e) => FileEvent::Failed(e),
                        });
                    }
                    ctx.request_repaint();
                });
            if let Err(e) = spawned {
                let _ = self.tx.send(FileEvent::Failed(format!(
                    "could not open a folder dialog: {e}"
                )));
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            let mut failed = Vec::new();
            for (name, bytes) in &files {
                if let Err(e) = super::web::download(name, bytes) {
                    failed.push(e);
                }
            }
            let _ = self.tx.send(if failed.is_empty() {
                FileEvent::Saved(format!("downloaded the {what}"))
            } else {
                FileEvent::Failed(failed.join("; "))
            });
            ctx.request_repaint();
        }
    }

    /// Native: ask for a folder to write a PNG frame sequence into; it arrives as
    /// [`FileEvent::FramesFolder`].
    #[cfg(not(target_arch = "wasm32"))]
    pub fn pick_frames_folder(&self, ctx: &egui::Context) {
        let tx = self.tx.clone();
        let ctx = ctx.clone();
        let spawned = std::thread::Builder::new()
            .name("frames-folder-dialog".into())
            .spawn(move || {
                let asked = std::time::Instant::now();
                let picked = rfd::FileDialog::new()
                    .set_title("Folder for the PNG frames of the 3D view")
                    .pick_folder();
                if picked.is_none() && asked.elapsed() < NO_DIALOG_SECS {
                    let _ = tx.send(FileEvent::Failed(NO_DIALOG.into()));
                }
                if let Some(dir) = picked {
                    let _ = tx.send(FileEvent::FramesFolder(dir));
                }
                ctx.request_repaint();
            });
        if let Err(e) = spawned {
            let _ = self.tx.send(FileEvent::Failed(format!(
                "could not open a folder dialog: {e}"
            )));
        }
    }

    /// Save `bytes` under a user-chosen path (native) or as a download named `file_name` (web).
    pub fn save(&mut self, ctx: &egui::Context, file_name: String, bytes: Vec<u8>) {
        if let Some(kept) = self.kept.as_mut() {
            kept.push((file_name, bytes));
            return;
        }
        let tx = self.tx.clone();
        let ctx = ctx.clone();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let spawned = std::thread::Builder::new()
                .name("save-dialog".into())
                .spawn(move || {
                    let ext = file_name.rsplit('.').next().unwrap_or("").to_owned();
                    let mut dialog = rfd::FileDialog::new()
                        .set_title("Save")
                        .set_file_name(&file_name);
                    if !ext.is_empty() {
                        dialog = dialog.add_filter(ext.as_str(), &[ext.as_str()]);
                    }
                    let asked = std::time::Instant::now();
                    let picked = dialog.save_file();
                    if picked.is_none() && asked.elapsed() < NO_DIALOG_SECS {
                        let _ = tx.send(FileEvent::Failed(NO_DIALOG.into()));
                        ctx.request_repaint();
                    }
                    if let Some(path) = picked {
                        let ev = match std::fs::write(&path, &bytes) {
                            Ok(()) => FileEvent::Saved(format!("saved {}", path.display())),
                            Err(e) => FileEvent::Failed(format!(
                                "could not write {}: {e}",
                                path.display()
                            )),
                        };
                        let _ = tx.send(ev);
                        ctx.request_repaint();
                    }
                });
            if let Err(e) = spawned {
                let _ = self.tx.send(FileEvent::Failed(format!(
                    "could not open a file dialog: {e}"
                )));
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            let ev = match super::web::download(&file_name, &bytes) {
                Ok(()) => FileEvent::Saved(format!("downloaded {file_name}")),
                Err(e) => FileEvent::Failed(e),
            };
            let _ = tx.send(ev);
            ctx.request_repaint();
        }
    }
}
