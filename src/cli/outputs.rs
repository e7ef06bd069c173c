//! Where `pwac compile` puts its files: on disk, or — for `pwac compile --check` — in memory,
//! to be compared with what the output directory holds. `--check` writes nothing: it does
//! not even create the output directory.
//!
//! Every file goes to disk atomically ([`write_atomic_with`]): it is written to a temporary
//! file beside it (same directory, so the rename stays on one file system) and renamed over
//! the final name only when complete. A failed write removes its temporary file. On SIGINT
//! ([`on_interrupt`]) the handler removes the temporary files of the writes under way, says
//! "interrupted" and exits with [`EXIT_INTERRUPTED`]; the watchdog of `--max-seconds`
//! ([`on_deadline`]) does the same when the budget is spent. The rename, the handler and the
//! watchdog take one lock, so each output file is either the old one or the complete new one,
//! never a part.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

/// The exit code of a run stopped by SIGINT (128 + the signal's number, as shells report it).
pub const EXIT_INTERRUPTED: i32 = 130;

/// The temporary files being written, and the lock that a rename and the SIGINT handler share.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Installs the SIGINT handler once per process (later calls do nothing). Without one (it
/// could not be installed), SIGINT ends the process at once; the renames still keep every
/// output whole, and a temporary file may be left beside it.
pub fn on_interrupt() {
    static INSTALLED: OnceLock<bool> = OnceLock::new();
    INSTALLED.get_or_init(|| {
        ctrlc::set_handler(|| {
            // Held until the process ends: no rename can follow.
            let pending = PENDING.lock().unwrap_or_else(|e| e.into_inner());
            for p in pending.iter() {
                let _ = std::fs::remove_file(p);
            }
            eprintln!(
                "interrupted: every output file is the old one or the complete new one ({} unfinished file(s) discarded)",
                pending.len()
            );
            std::process::exit(EXIT_INTERRUPTED);
        })
        .is_ok()
    });
}

/// How far past `--max-seconds T` the watchdog of [`on_deadline`] lets a run go, as a share
/// of T: the run's own stops (refinement starts no round after T) come first; this is the
/// backstop of a round, a solve or a write that outlasts them. It is half of the 10 % the
/// budget promises, the other half left for ending the process.
pub const DEADLINE_GRACE: f64 = 0.05;

/// Starts the watchdog of `--max-seconds`: at `start + seconds × (1 + DEADLINE_GRACE)` it
/// takes the lock of the renames, removes the temporary files of the writes under way and the
/// directories of `made` (deepest first) that are still empty, reports `pwac::cli::out_of_time`
/// and exits with [`super::EXIT_INPUT`]; the files already renamed are complete. A run that
/// ends first never hears of it (the thread dies with the process).
pub fn on_deadline(start: std::time::Instant, seconds: f64, made: Vec<PathBuf>) {
    let budget = std::time::Duration::from_secs_f64(seconds * (1.0 + DEADLINE_GRACE));
    let spawned = std::thread::Builder::new()
        .name("pwac-deadline".into())
        .spawn(move || {
            let end = start + budget;
            // `sleep` may wake early (signals): sleep again until the end has passed.
            loop {
                let now = std::time::Instant::now();
                if now >= end {
                    break;
                }
                std::thread::sleep(end - now);
            }
            // Held until the process ends: no rename can follow.
            let pending = PENDING.lock().unwrap_or_else(|e| e.into_inner());
            for p in pending.iter() {
                let _ = std::fs::remove_file(p);
            }
            // `remove_dir` removes empty directories only: files written stay.
            for d in &made {
                if std::fs::remove_dir(d).is_err() {
                    break;
                }
            }
            super::error::RunError::OutOfTime {
                seconds,
                elapsed: start.elapsed().as_secs_f64(),
                discarded: pending.len(),
            }
            .report();
            std::process::exit(super::EXIT_INPUT);
        });
    if spawned.is_err() {
        eprintln!("warning: cannot start the watchdog of `--max-seconds`: the run is not bounded");
    }
}

/// The temporary file of `path`: a hidden name in the same directory, unique per process.
fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.pwac-tmp", std::process::id()))
}

/// Writes `path` atomically with `f` (see the module's doc); the error is the system's or
/// `f`'s, as text.
pub fn write_atomic_with(
    path: &Path,
    f: impl FnOnce(&mut dyn Write) -> Result<(), String>,
) -> Result<(), String> {
    let tmp = temp_path(path);
    let file = {
        // Registered and created under the lock, so the handler removes it if it runs.
        let mut pending = PENDING.lock().map_err(|e| e.to_string())?;
        pending.push(tmp.clone());
        std::fs::File::create(&tmp).map_err(|e| e.to_string())
    };
    let written = file.and_then(|file| {
        let mut w = std::io::BufWriter::new(file);
        f(&mut w)?;
        w.flush().map_err(|e| e.to_string())
    });
    let mut pending = PENDING.lock().map_err(|e| e.to_string())?;
    pending.retain(|p| *p != tmp);
    let done = written.and_then(|()| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    write_atomic_with(path, |w| w.write_all(bytes).map_err(|e| e.to_string()))
}

/// The destination of the emitted files.
#[derive(Debug)]
pub enum Sink {
    /// Write the files.
    Disk,
    /// Keep the files' bytes, by path.
    Memory(Mutex<BTreeMap<PathBuf, Vec<u8>>>),
}

impl Sink {
    /// A sink for `--check` (`true`) or for writing.
    pub fn new(check: bool) -> Sink {
        if check {
            Sink::Memory(Mutex::new(BTreeMap::new()))
        } else {
            Sink::Disk
        }
    }

    /// Creates the output directory (on disk only).
    pub fn create_dir(&self, dir: &Path) -> Result<(), String> {
        match self {
            Sink::Disk => std::fs::create_dir_all(dir)
                .map_err(|e| format!("cannot create `{}`: {e}", dir.display())),
            Sink::Memory(_) => Ok(()),
        }
    }

    /// Puts a whole file.
    pub fn put(&self, path: PathBuf, bytes: impl AsRef<[u8]>) -> Result<(), String> {
        self.put_with(path, |w| {
            w.write_all(bytes.as_ref()).map_err(|e| e.to_string())
        })
    }

    /// Puts a file written by `f` (streamed to disk, so that a large abstraction is never
    /// held in memory twice).
    pub fn put_with(
        &self,
        path: PathBuf,
        f: impl FnOnce(&mut dyn Write) -> Result<(), String>,
    ) -> Result<(), String> {
        let fail = |e: String| format!("cannot write `{}`: {e}", path.display());
        match self {
            Sink::Disk => write_atomic_with(&path, f).map_err(fail),
            Sink::Memory(files) => {
                let mut buf = Vec::new();
                f(&mut buf).map_err(fail)?;
                if let Ok(mut m) = files.lock() {
                    m.insert(path, buf);
                }
                Ok(())
            }
        }
    }

    /// The files kept in memory (empty for [`Sink::Disk`]).
    pub fn into_files(self) -> BTreeMap<PathBuf, Vec<u8>> {
        match self {
            Sink::Disk => BTreeMap::new(),
            Sink::Memory(m) => m.into_inner().unwrap_or_default(),
        }
    }
}
