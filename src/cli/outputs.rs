//! Where `pwac compile` puts its files: on disk, or — for `pwac compile --check` — in memory,
//! to be compared with what the output directory holds. `--check` writes nothing: it does
//! not even create the output directory.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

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
            Sink::Disk => {
                let mut file = std::fs::File::create(&path).map_err(|e| fail(e.to_string()))?;
                f(&mut file).map_err(fail)
            }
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
