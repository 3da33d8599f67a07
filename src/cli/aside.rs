//! Room for a run's files where an earlier run left its own: the old files are renamed to hidden
//! names and removed on a thread of their own while the new run goes on.
//!
//! Opening an existing file with truncation is slow on ext4: freeing an 18 MB trajectory.csv's
//! blocks took 10–15 ms, and the next truncation (a 2 kB summary.json) waited 17 ms more for the
//! journal (`strace -T` of `containment run paper --out DIR`, DIR holding the previous run's
//! files; a fresh DIR spent 0.4 ms in both places). A rename to a new name costs neither.

use std::path::{Path, PathBuf};

/// Earlier files moved aside; they are gone once this is dropped.
pub struct MovedAside(Option<std::thread::JoinHandle<()>>);

impl MovedAside {
    /// Move those of `names` that are regular files in `dir` to hidden names there, and start
    /// removing them. A file that cannot be moved stays where it is (and is overwritten as before).
    pub fn start(dir: &Path, names: impl IntoIterator<Item = String>) -> Self {
        let pid = std::process::id();
        let moved: Vec<PathBuf> = names
            .into_iter()
            .filter_map(|name| {
                let from = dir.join(&name);
                let to = dir.join(format!(".{name}.{pid}.old"));
                let regular = std::fs::symlink_metadata(&from).is_ok_and(|m| m.is_file());
                (regular && !to.exists() && std::fs::rename(&from, &to).is_ok()).then_some(to)
            })
            .collect();
        if moved.is_empty() {
            return Self(None);
        }
        let remove = |moved: Vec<PathBuf>| {
            for path in moved {
                let _ = std::fs::remove_file(path);
            }
        };
        let kept = moved.clone();
        match std::thread::Builder::new()
            .name("remove old outputs".into())
            .spawn(move || remove(moved))
        {
            Ok(handle) => Self(Some(handle)),
            Err(_) => {
                remove(kept);
                Self(None)
            }
        }
    }
}

impl Drop for MovedAside {
    fn drop(&mut self) {
        if let Some(handle) = self.0.take() {
            let _ = handle.join();
        }
    }
}
