//! What a review reads first: the model edit over all files (each phrase once), then the
//! effect per controller — coverage before → after, realizability, the winning area gained
//! and lost (by geometry, [`super::winning`]) — as plain text or as the summary table of a
//! pull-request comment.

use super::provenance::SETTINGS_ONLY;
use super::winning::GainLoss;
use super::{ControllerDiff, Detail, FileDiff, Report, Status};
use std::fmt::Write as _;

/// The model edit of a set of files: every file's phrases, each once, in the order met (the
/// files are sorted by name); settings last. "Only the settings differ" is said only when no
/// file names another edit.
pub fn model_edit(files: &[FileDiff]) -> Vec<String> {
    let mut model: Vec<String> = Vec::new();
    let mut settings: Vec<String> = Vec::new();
    for f in files {
        let lines = match &f.detail {
            Detail::Abstraction(a) => &a.model,
            Detail::Controller(c) => &c.model,
            Detail::Automaton(a) => &a.model,
            _ => continue,
        };
        for l in lines {
            let to = if l.starts_with("settings ") || l == SETTINGS_ONLY {
                &mut settings
            } else {
                &mut model
            };
            if !to.contains(l) {
                to.push(l.clone());
            }
        }
    }
    if !model.is_empty() {
        settings.retain(|l| l != SETTINGS_ONLY);
    }
    model.extend(settings);
    model
}

/// A controller's line of the summary: the spec (from the file name) and its diff.
fn controllers(r: &Report) -> Vec<(String, &ControllerDiff)> {
    r.files
        .iter()
        .filter_map(|f| match &f.detail {
            Detail::Controller(c) => {
                let stem = f.file.trim_end_matches(".controller.json");
                let spec = stem.split_once('.').map_or(stem, |(_, s)| s);
                Some((spec.to_string(), c))
            }
            _ => None,
        })
        .collect()
}

/// A percentage for the summary: two decimals.
fn pct(v: Option<f64>) -> String {
    v.map_or("–".into(), |p| format!("{p:.2} %"))
}

fn coverage(c: &ControllerDiff) -> String {
    let (a, b) = c.coverage_percent;
    if a == b {
        pct(b)
    } else {
        format!("{} → {}", pct(a), pct(b))
    }
}

fn realizable(c: &ControllerDiff) -> String {
    let word = |v: Option<bool>| match v {
        Some(true) => "yes",
        Some(false) => "no",
        None => "–",
    };
    let (a, b) = c.realizable;
    if a == b {
        word(b).into()
    } else {
        format!("{} → {}", word(a), word(b))
    }
}

fn gain_loss(g: &GainLoss) -> String {
    format!("+{:.2} % −{:.2} %", g.gained_percent, g.lost_percent)
}

/// The summary as text: `model edit:` then `controllers:`.
pub fn text(r: &Report, s: &mut String) {
    if !r.model.is_empty() {
        let _ = writeln!(s, "model edit:");
        for l in &r.model {
            let _ = writeln!(s, "  {l}");
        }
    }
    let cs = controllers(r);
    if !cs.is_empty() {
        let _ = writeln!(s, "controllers:");
    }
    for (spec, c) in cs {
        let mut line = format!(
            "  `{spec}`: coverage {}, realizable {}",
            coverage(c),
            realizable(c)
        );
        if let Some(w) = &c.winning {
            if w.method == "exact" {
                let _ = write!(line, "; winning area {} of X", gain_loss(&w.total));
            }
            let _ = write!(
                line,
                "; cells {} kept ({} renamed), {} new, {} gone",
                w.cells_kept, w.cells_renamed, w.cells_new, w.cells_gone
            );
        }
        let _ = writeln!(s, "{line}");
        if let Some(w) = &c.winning {
            if w.method != "exact" {
                let _ = writeln!(s, "    winning area: {}", w.method);
            }
            for (m, g) in &w.by_mode {
                let _ = writeln!(s, "    mode `{m}`: {}", gain_loss(g));
            }
            for (m, g) in &w.by_region {
                let _ = writeln!(s, "    region `{m}`: {}", gain_loss(g));
            }
        }
    }
    let renamed: Vec<&FileDiff> = r
        .files
        .iter()
        .filter(|f| f.status == Status::Renamed)
        .collect();
    for f in renamed {
        if let Some(o) = &f.renamed_from {
            let _ = writeln!(s, "renamed: {o} → {}", f.file);
        }
    }
}

/// The summary as Markdown: the model edit as a list, one table row per controller, the
/// per-mode and per-region areas folded.
pub fn markdown(r: &Report, s: &mut String) {
    if !r.model.is_empty() {
        let _ = writeln!(s, "**Model edit**\n");
        for l in &r.model {
            let _ = writeln!(s, "- {l}");
        }
        s.push('\n');
    }
    let cs = controllers(r);
    if cs.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "| controller | coverage | realizable | winning area (% of X) | cells kept (renamed) / new / gone |"
    );
    let _ = writeln!(s, "|---|---:|:---:|---:|---:|");
    for (spec, c) in &cs {
        let (area, cells) = match &c.winning {
            Some(w) => (
                if w.method == "exact" {
                    gain_loss(&w.total)
                } else {
                    "not computed".into()
                },
                format!(
                    "{} ({}) / {} / {}",
                    w.cells_kept, w.cells_renamed, w.cells_new, w.cells_gone
                ),
            ),
            None => ("–".into(), "–".into()),
        };
        let _ = writeln!(
            s,
            "| `{spec}` | {} | {} | {area} | {cells} |",
            coverage(c),
            realizable(c)
        );
    }
    s.push('\n');
    let detailed: Vec<_> = cs
        .iter()
        .filter_map(|(spec, c)| c.winning.as_ref().map(|w| (spec, w)))
        .filter(|(_, w)| !w.by_mode.is_empty() || !w.by_region.is_empty() || w.method != "exact")
        .collect();
    if detailed.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "<details><summary>winning area by mode and region</summary>\n"
    );
    for (spec, w) in detailed {
        let _ = writeln!(s, "`{spec}` ({}):\n", w.method);
        if w.method != "exact" {
            continue;
        }
        let _ = writeln!(s, "| where | gained | lost |\n|---|---:|---:|");
        let rows = w
            .by_mode
            .iter()
            .map(|(m, g)| (format!("mode `{m}`"), g))
            .chain(
                w.by_region
                    .iter()
                    .map(|(m, g)| (format!("region `{m}`"), g)),
            );
        for (k, g) in rows {
            let _ = writeln!(
                s,
                "| {k} | {:.2} % | {:.2} % |",
                g.gained_percent, g.lost_percent
            );
        }
        s.push('\n');
    }
    let _ = writeln!(s, "</details>\n");
}
