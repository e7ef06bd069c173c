//! The two sides of `pwac diff` on disk: two directories (files matched by name) or two
//! files. Abstraction and controller files — the large ones — are recognised by their head
//! and compared as streams ([`super::stream`], [`super::reduced`]), one pair at a time: never
//! read whole, equal bytes checked chunk by chunk.

use super::{abstraction, diff_bytes, diff_sets, Detail, DiffError, FileDiff, Report, Status};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Files by name: their bytes.
type Files = BTreeMap<String, Vec<u8>>;

/// Reads the output files of a directory (not recursive): `*.json`, `*.dot`, `*.svg`.
pub fn read_dir(dir: &Path) -> Result<BTreeMap<String, Vec<u8>>, DiffError> {
    Ok(read_dir_but(dir, false)?.0)
}

/// The same; with `stream`, abstraction files are not read but named apart (compared as
/// streams).
fn read_dir_but(dir: &Path, stream: bool) -> Result<(Files, BTreeSet<String>), DiffError> {
    let mut big = BTreeSet::new();
    let err = |e: std::io::Error| DiffError::Read {
        path: dir.display().to_string(),
        reason: e.to_string(),
    };
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(dir).map_err(err)? {
        let entry = entry.map_err(err)?;
        let path = entry.path();
        let wanted = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| matches!(e, "json" | "dot" | "svg"));
        if !wanted || !path.is_file() {
            continue;
        }
        let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        if stream && {
            let head = head_of(&path);
            is_abstraction(&head) || is_controller(&head)
        } {
            big.insert(name.to_string());
            continue;
        }
        let bytes = std::fs::read(&path).map_err(|e| DiffError::Read {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        out.insert(name.to_string(), bytes);
    }
    Ok((out, big))
}

/// Bytes of the head in which an abstraction file names its format.
const SNIFF_BYTES: usize = 512;

/// The document is a `pwac-abstraction` (its `format` comes first, as pwac writes it).
pub(super) fn is_abstraction(head: &[u8]) -> bool {
    let head = &head[..head.len().min(SNIFF_BYTES)];
    let text = String::from_utf8_lossy(head);
    text.contains(r#""format": "pwac-abstraction""#)
        || text.contains(r#""format":"pwac-abstraction""#)
}

/// The document is a `pwac-controller` (its `format` comes first, as pwac writes it).
pub(super) fn is_controller(head: &[u8]) -> bool {
    let head = &head[..head.len().min(SNIFF_BYTES)];
    let text = String::from_utf8_lossy(head);
    text.contains(r#""format": "pwac-controller""#)
        || text.contains(r#""format":"pwac-controller""#)
}

/// The first bytes of a file.
fn head_of(p: &Path) -> Vec<u8> {
    use std::io::Read;
    let mut buf = vec![0; SNIFF_BYTES];
    let n = std::fs::File::open(p)
        .and_then(|mut f| f.read(&mut buf))
        .unwrap_or(0);
    buf.truncate(n);
    buf
}

/// Two files have the same bytes (read in chunks, never whole).
fn same_bytes(a: &Path, b: &Path) -> Result<bool, DiffError> {
    use std::io::Read;
    let open = |p: &Path| {
        std::fs::File::open(p).map_err(|e| DiffError::Read {
            path: p.display().to_string(),
            reason: e.to_string(),
        })
    };
    let (fa, fb) = (open(a)?, open(b)?);
    let len = |f: &std::fs::File| f.metadata().map(|m| m.len()).unwrap_or(0);
    if len(&fa) != len(&fb) {
        return Ok(false);
    }
    let (mut ra, mut rb) = (std::io::BufReader::new(fa), std::io::BufReader::new(fb));
    let (mut xa, mut xb) = (vec![0u8; 1 << 16], vec![0u8; 1 << 16]);
    loop {
        let n = ra.read(&mut xa).unwrap_or(0);
        if n == 0 {
            return Ok(true);
        }
        if rb.read_exact(&mut xb[..n]).is_err() || xa[..n] != xb[..n] {
            return Ok(false);
        }
    }
}

/// Two files compared by `detail` (their paths) unless their bytes are equal: their name in
/// the report is `file`.
fn streamed(
    old: &Path,
    new: &Path,
    file: String,
    detail: impl FnOnce(&str, &str) -> Result<Detail, DiffError>,
) -> Result<FileDiff, DiffError> {
    let status = if same_bytes(old, new)? {
        Status::Same
    } else {
        Status::Changed
    };
    let detail = match status {
        Status::Same => Detail::None,
        _ => detail(&old.display().to_string(), &new.display().to_string())?,
    };
    Ok(FileDiff {
        file,
        status,
        renamed_from: None,
        detail,
    })
}

/// Two abstraction files compared as streams.
fn abstraction_paths(old: &Path, new: &Path, file: String) -> Result<FileDiff, DiffError> {
    streamed(old, new, file, |a, b| {
        Ok(Detail::Abstraction(abstraction::abstraction_files(a, b)?))
    })
}

/// Two controller files compared as streams (entries reduced as they are read).
fn controller_paths(old: &Path, new: &Path, file: String) -> Result<FileDiff, DiffError> {
    streamed(old, new, file, |a, b| {
        let (x, y) = (
            super::reduced::reduce_file(a)?,
            super::reduced::reduce_file(b)?,
        );
        Ok(Detail::Controller(super::controller(a, &x, b, &y)?))
    })
}

/// Two directories: abstraction and controller files (the large ones) compared as streams,
/// one pair at a time; the rest in memory.
fn diff_dirs(old: &Path, new: &Path) -> Result<Report, DiffError> {
    let (mut a, big_a) = read_dir_but(old, true)?;
    let (mut b, big_b) = read_dir_but(new, true)?;
    let both: Vec<String> = big_a.intersection(&big_b).cloned().collect();
    // An abstraction on one side only is read after all (it is only listed).
    let read = |dir: &Path, n: &String| {
        std::fs::read(dir.join(n)).map_err(|e| DiffError::Read {
            path: dir.join(n).display().to_string(),
            reason: e.to_string(),
        })
    };
    for n in big_a.difference(&big_b) {
        a.insert(n.clone(), read(old, n)?);
    }
    for n in big_b.difference(&big_a) {
        b.insert(n.clone(), read(new, n)?);
    }
    let mut files = diff_sets(&a, &b)?.files;
    for n in both {
        let (po, pn) = (old.join(&n), new.join(&n));
        files.push(
            if is_abstraction(&head_of(&po)) && is_abstraction(&head_of(&pn)) {
                abstraction_paths(&po, &pn, n)?
            } else if is_controller(&head_of(&po)) && is_controller(&head_of(&pn)) {
                controller_paths(&po, &pn, n)?
            } else {
                // Of two kinds: compared in memory, which says so.
                let read = |p: &Path| {
                    std::fs::read(p).map_err(|e| DiffError::Read {
                        path: p.display().to_string(),
                        reason: e.to_string(),
                    })
                };
                let mut f = diff_bytes(&n, &read(&po)?, &n, &read(&pn)?)?;
                f.file = n;
                f
            },
        );
    }
    files.sort_by(|x, y| x.file.cmp(&y.file));
    Ok(Report::of(files))
}

/// Compares two paths: two directories, or two files of one format.
pub fn diff_paths(old: &Path, new: &Path) -> Result<Report, DiffError> {
    let read = |p: &Path| {
        std::fs::read(p).map_err(|e| DiffError::Read {
            path: p.display().to_string(),
            reason: e.to_string(),
        })
    };
    match (old.is_dir(), new.is_dir()) {
        (true, true) => diff_dirs(old, new),
        (false, false) if is_abstraction(&head_of(old)) && is_abstraction(&head_of(new)) => {
            let name = new
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("file")
                .to_string();
            Ok(Report::of(vec![abstraction_paths(old, new, name)?]))
        }
        (false, false) if is_controller(&head_of(old)) && is_controller(&head_of(new)) => {
            let name = new
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("file")
                .to_string();
            Ok(Report::of(vec![controller_paths(old, new, name)?]))
        }
        (false, false) => {
            let (a, b) = (read(old)?, read(new)?);
            let name = new
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("file")
                .to_string();
            let mut f = diff_bytes(
                &old.display().to_string(),
                &a,
                &new.display().to_string(),
                &b,
            )?;
            f.file = name;
            Ok(Report::of(vec![f]))
        }
        (o, _) => {
            let kind = |d: bool| if d { "a directory" } else { "a file" }.to_string();
            Err(DiffError::Mismatch {
                old: old.display().to_string(),
                old_kind: kind(o),
                new: new.display().to_string(),
                new_kind: kind(!o),
            })
        }
    }
}
