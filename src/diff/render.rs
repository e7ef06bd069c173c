//! The three renderings of a [`Report`]: plain text for a terminal, Markdown to paste into a
//! pull-request comment, JSON for tools. Text and Markdown list at most [`LIST_LIMIT`] names
//! per list (with the count of the rest); JSON lists everything.

use super::{
    AbstractionDiff, AutomatonDiff, ControllerDiff, Detail, FileDiff, Report, RowDelta, Status,
};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Names shown per list in text and Markdown.
pub const LIST_LIMIT: usize = 8;

/// The columns of the orders/rounds table, in the order shown (others follow, sorted).
const ROW_COLUMNS: &[&str] = &[
    "states",
    "transitions",
    "granularity",
    "granularity_euclid",
    "coverage",
    "seconds",
];

fn status_word(s: Status) -> &'static str {
    match s {
        Status::Same => "same",
        Status::Changed => "changed",
        Status::Added => "added (only in NEW)",
        Status::Removed => "removed (only in OLD)",
        Status::Renamed => "renamed",
    }
}

/// At most [`LIST_LIMIT`] items, then `… N more`.
fn limited<T>(items: &[T], show: impl Fn(&T) -> String) -> String {
    let mut parts: Vec<String> = items.iter().take(LIST_LIMIT).map(show).collect();
    if items.len() > LIST_LIMIT {
        parts.push(format!("… {} more", items.len() - LIST_LIMIT));
    }
    parts.join(", ")
}

fn scalar(v: Option<&Value>) -> String {
    match v {
        None => "–".into(),
        Some(Value::Null) => "null".into(),
        Some(v) => super::super::emit::layout::compact(v),
    }
}

/// `a → b` (or `a` when equal) for every column of a row.
fn row_all_cells(r: &RowDelta) -> Vec<(String, String)> {
    let empty = BTreeMap::new();
    let (o, n) = (
        r.old.as_ref().unwrap_or(&empty),
        r.new.as_ref().unwrap_or(&empty),
    );
    let cols: std::collections::BTreeSet<&String> = o.keys().chain(n.keys()).collect();
    cols.into_iter()
        .map(|c| {
            let (x, y) = (scalar(o.get(c)), scalar(n.get(c)));
            let cell = if x == y { x } else { format!("{x} → {y}") };
            (c.clone(), cell)
        })
        .collect()
}

/// Columns always shown for a row that differs, for context.
const ROW_CONTEXT: &[&str] = &["states", "transitions"];

/// `a → b` for the columns of a row that differ, beside the [`ROW_CONTEXT`] columns (all
/// columns when one side is missing).
fn row_cells(r: &RowDelta) -> Vec<(String, String)> {
    let empty = BTreeMap::new();
    let (o, n) = (
        r.old.as_ref().unwrap_or(&empty),
        r.new.as_ref().unwrap_or(&empty),
    );
    let mut cols: Vec<&str> = ROW_COLUMNS.to_vec();
    for k in o.keys().chain(n.keys()) {
        if !cols.contains(&k.as_str()) {
            cols.push(k);
        }
    }
    cols.into_iter()
        .filter(|c| o.contains_key(*c) || n.contains_key(*c))
        .filter(|c| {
            r.old.is_none() || r.new.is_none() || ROW_CONTEXT.contains(c) || o.get(*c) != n.get(*c)
        })
        .map(|c| {
            let (x, y) = (scalar(o.get(c)), scalar(n.get(c)));
            let cell = if x == y { x } else { format!("{x} → {y}") };
            (c.to_string(), cell)
        })
        .collect()
}

fn pct(v: Option<f64>) -> String {
    v.map_or("–".into(), |p| format!("{p:.4} %"))
}

fn signed(n: usize, sign: char) -> String {
    format!("{sign}{n}")
}

/// The report as plain text.
pub fn text(r: &Report) -> String {
    let mut s = String::new();
    if r.is_equal() {
        let _ = writeln!(s, "no differences ({} file(s) compared)", r.files.len());
        return s;
    }
    super::summary::text(r, &mut s);
    let _ = writeln!(s, "files:");
    for f in r.files.iter().filter(|f| f.status != Status::Same) {
        match &f.renamed_from {
            Some(o) => writeln!(s, "{}: renamed from {o}", f.file),
            None => writeln!(s, "{}: {}", f.file, status_word(f.status)),
        }
        .unwrap_or_default();
        match &f.detail {
            Detail::None => {}
            Detail::Text(t) => {
                let _ = writeln!(s, "  lines: +{} −{}", t.lines_added, t.lines_removed);
            }
            Detail::Abstraction(a) => abstraction_text(&mut s, a),
            Detail::Automaton(a) => {
                model_text(&mut s, &a.model);
                automaton_text(&mut s, a, "  ")
            }
            Detail::Controller(c) => controller_text(&mut s, c),
        }
    }
    let same = r.files.iter().filter(|f| f.status == Status::Same).count();
    let _ = writeln!(
        s,
        "{} file(s) differ, {same} identical",
        r.files.len() - same
    );
    s
}

/// The model edit first: what changed in what the file was built from.
fn model_text(s: &mut String, model: &[String]) {
    for line in model {
        let _ = writeln!(s, "  model: {line}");
    }
}

/// The same for Markdown.
fn model_markdown(s: &mut String, model: &[String]) {
    if !model.is_empty() {
        let _ = writeln!(
            s,
            "What changed in the model:
"
        );
        for line in model {
            let _ = writeln!(s, "- {line}");
        }
        let _ = writeln!(s);
    }
}

fn abstraction_text(s: &mut String, a: &AbstractionDiff) {
    model_text(s, &a.model);
    if !a.head.is_empty() {
        let _ = writeln!(s, "  head: {}", a.head.join(", "));
    }
    if !a.rows.is_empty() {
        let key = if a.table == "rounds" {
            "round"
        } else {
            "order"
        };
        let _ = writeln!(s, "  {}:", a.table);
        for r in &a.rows {
            let cells: Vec<String> = row_cells(r)
                .into_iter()
                .map(|(c, v)| format!("{c} {v}"))
                .collect();
            let _ = writeln!(s, "    {key} {}: {}", r.index, cells.join(", "));
        }
    }
    let (add, rem, chg) = group_totals(a);
    let (ren, ex) = a.groups.values().fold((0, 0), |(x, y), d| {
        (x + d.renamed.len(), y + d.exits_changed.len())
    });
    let _ = writeln!(
        s,
        "  states: {} → {} ({} added, {} removed, {chg} reshaped; same polytope: {ren} renamed, {ex} with other exits)",
        a.counts.old_states,
        a.counts.new_states,
        signed(add, '+'),
        signed(rem, '−'),
    );
    for (g, d) in &a.groups {
        let _ = writeln!(
            s,
            "    {g}: +{} −{} ~{} renamed {} exits {}",
            d.added.len(),
            d.removed.len(),
            d.changed.len(),
            d.renamed.len(),
            d.exits_changed.len()
        );
        for (word, list) in [
            ("added", &d.added),
            ("removed", &d.removed),
            ("reshaped", &d.changed),
            ("other exits", &d.exits_changed),
        ] {
            if !list.is_empty() {
                let _ = writeln!(s, "      {word}: {}", limited(list, |n| n.clone()));
            }
        }
        if !d.renamed.is_empty() {
            let show = |p: &(String, String)| format!("{} → {}", p.0, p.1);
            let _ = writeln!(s, "      renamed: {}", limited(&d.renamed, show));
        }
    }
    let _ = writeln!(
        s,
        "  transitions: {} → {} (+{} added, −{} removed, {} relabelled)",
        a.counts.old_transitions,
        a.counts.new_transitions,
        a.transitions_added.len(),
        a.transitions_removed.len(),
        a.transitions_relabelled.len()
    );
    let edge = |e: &(super::Name, super::Name)| format!("{} -> {}", e.0, e.1);
    for (word, list) in [
        ("added", &a.transitions_added),
        ("removed", &a.transitions_removed),
        ("relabelled", &a.transitions_relabelled),
    ] {
        if !list.is_empty() {
            let _ = writeln!(s, "    {word}: {}", limited(list, edge));
        }
    }
}

fn group_totals(a: &AbstractionDiff) -> (usize, usize, usize) {
    a.groups.values().fold((0, 0, 0), |(x, y, z), d| {
        (x + d.added.len(), y + d.removed.len(), z + d.changed.len())
    })
}

fn automaton_text(s: &mut String, a: &AutomatonDiff, pad: &str) {
    if !a.head.is_empty() {
        let _ = writeln!(s, "{pad}head: {}", a.head.join(", "));
    }
    let _ = writeln!(
        s,
        "{pad}states: {} → {}{}",
        a.states.0,
        a.states.1,
        if a.states_changed.is_empty() {
            String::new()
        } else {
            format!(
                " (changed: {})",
                limited(&a.states_changed, |q| q.to_string())
            )
        }
    );
    for (word, list) in [
        ("edges added", &a.transitions_added),
        ("edges removed", &a.transitions_removed),
    ] {
        if !list.is_empty() {
            let _ = writeln!(s, "{pad}{word}: {}", limited(list, |e| e.clone()));
        }
    }
}

fn controller_text(s: &mut String, c: &ControllerDiff) {
    model_text(s, &c.model);
    if !c.head.is_empty() {
        let _ = writeln!(s, "  head: {}", c.head.join(", "));
    }
    let _ = writeln!(
        s,
        "  coverage: {} → {}",
        pct(c.coverage_percent.0),
        pct(c.coverage_percent.1)
    );
    if c.realizable.0 != c.realizable.1 {
        let _ = writeln!(
            s,
            "  realizable: {} → {}",
            scalar(c.realizable.0.map(Value::Bool).as_ref()),
            scalar(c.realizable.1.map(Value::Bool).as_ref())
        );
    }
    let _ = writeln!(
        s,
        "  winning cells: {} → {} (+{} −{})",
        c.counts.old_states,
        c.counts.new_states,
        c.winning_added.len(),
        c.winning_removed.len()
    );
    for (word, list) in [("won", &c.winning_added), ("lost", &c.winning_removed)] {
        if !list.is_empty() {
            let _ = writeln!(s, "    {word}: {}", limited(list, |n| n.clone()));
        }
    }
    let _ = writeln!(
        s,
        "  entries: {} → {} (+{} added, −{} removed, {} changed)",
        c.counts.old_transitions,
        c.counts.new_transitions,
        c.entries_added.len(),
        c.entries_removed.len(),
        c.entries_changed.len()
    );
    let entry = |e: &(String, u64)| format!("{} q{}", e.0, e.1);
    if !c.entries_changed.is_empty() {
        let _ = writeln!(s, "    changed: {}", limited(&c.entries_changed, entry));
    }
    if let Some(a) = &c.automaton {
        let _ = writeln!(s, "  automaton:");
        automaton_text(s, a, "    ");
    }
}

/// The report as Markdown (for a pull-request comment).
pub fn markdown(r: &Report) -> String {
    let mut s = String::new();
    let differ = r.files.iter().filter(|f| f.status != Status::Same).count();
    let _ = writeln!(
        s,
        "## pwac diff: {differ} file(s) differ, {} identical\n",
        r.files.len() - differ
    );
    super::summary::markdown(r, &mut s);
    if differ > 0 {
        let _ = writeln!(s, "<details><summary>files</summary>\n");
        for f in r.files.iter().filter(|f| f.status != Status::Same) {
            file_markdown(&mut s, f);
        }
        let _ = writeln!(s, "</details>");
    }
    s
}

fn code(x: &str) -> String {
    format!("`{}`", x.replace('`', "'"))
}

fn names_md(list: &[String]) -> String {
    limited(list, |n| code(n))
}

fn file_markdown(s: &mut String, f: &FileDiff) {
    match &f.renamed_from {
        Some(o) => writeln!(s, "### {} — renamed from {}\n", code(&f.file), code(o)),
        None => writeln!(s, "### {} — {}\n", code(&f.file), status_word(f.status)),
    }
    .unwrap_or_default();
    match &f.detail {
        Detail::None => {}
        Detail::Text(t) => {
            let _ = writeln!(
                s,
                "{} lines added, {} removed.\n",
                t.lines_added, t.lines_removed
            );
        }
        Detail::Abstraction(a) => abstraction_markdown(s, a),
        Detail::Automaton(a) => {
            model_markdown(s, &a.model);
            automaton_markdown(s, a)
        }
        Detail::Controller(c) => controller_markdown(s, c),
    }
}

/// An abstraction's part of a file's section: the model edit, the table of rows, the states
/// per group and the transitions.
fn abstraction_markdown(s: &mut String, a: &AbstractionDiff) {
    model_markdown(s, &a.model);
    if !a.head.is_empty() {
        let head: Vec<String> = a.head.iter().map(|h| code(h)).collect();
        let _ = writeln!(s, "Changed head fields: {}.\n", head.join(", "));
    }
    if !a.rows.is_empty() {
        let key = if a.table == "rounds" {
            "round"
        } else {
            "order"
        };
        // The union of the rows' columns, in the table's order.
        let mut cols: Vec<String> = Vec::new();
        for r in &a.rows {
            for (c, _) in row_cells(r) {
                if !cols.contains(&c) {
                    cols.push(c);
                }
            }
        }
        let pos = |c: &String| {
            ROW_COLUMNS
                .iter()
                .position(|k| k == c)
                .unwrap_or(ROW_COLUMNS.len())
        };
        cols.sort_by_key(|c| (pos(c), c.clone()));
        let _ = writeln!(s, "| {key} | {} |", cols.join(" | "));
        let _ = writeln!(s, "|---:|{}", "---:|".repeat(cols.len()));
        for r in &a.rows {
            // Every column of the table, unchanged values too.
            let cells: BTreeMap<String, String> = row_all_cells(r).into_iter().collect();
            let vals: Vec<String> = cols
                .iter()
                .map(|c| cells.get(c).cloned().unwrap_or_else(|| "–".into()))
                .collect();
            let _ = writeln!(s, "| {} | {} |", r.index, vals.join(" | "));
        }
        s.push('\n');
    }
    let (add, rem, chg) = group_totals(a);
    let _ = writeln!(
        s,
        "**States** {} → {}: {add} added, {rem} removed, {chg} reshaped (renamed with the same polytope: see the table).\n",
        a.counts.old_states, a.counts.new_states
    );
    if !a.groups.is_empty() {
        let _ = writeln!(
            s,
            "| mode{{regions}} | added | removed | reshaped | renamed | other exits |"
        );
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|");
        for (g, d) in &a.groups {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} |",
                code(g),
                d.added.len(),
                d.removed.len(),
                d.changed.len(),
                d.renamed.len(),
                d.exits_changed.len()
            );
        }
        let _ = writeln!(s, "\n<details><summary>state names</summary>\n");
        for (g, d) in &a.groups {
            for (word, list) in [
                ("added", &d.added),
                ("removed", &d.removed),
                ("reshaped", &d.changed),
                ("with other exits", &d.exits_changed),
            ] {
                if !list.is_empty() {
                    let _ = writeln!(s, "- {} {word}: {}", code(g), names_md(list));
                }
            }
        }
        let _ = writeln!(s, "\n</details>\n");
    }
    let _ = writeln!(
        s,
        "**Transitions** {} → {}: {} added, {} removed, {} relabelled.\n",
        a.counts.old_transitions,
        a.counts.new_transitions,
        a.transitions_added.len(),
        a.transitions_removed.len(),
        a.transitions_relabelled.len()
    );
}

/// A controller's part of a file's section: the model edit, old against new, the winning
/// cells and the entries, and its automaton.
fn controller_markdown(s: &mut String, c: &ControllerDiff) {
    model_markdown(s, &c.model);
    if !c.head.is_empty() {
        let head: Vec<String> = c.head.iter().map(|h| code(h)).collect();
        let _ = writeln!(s, "Changed head fields: {}.\n", head.join(", "));
    }
    let _ = writeln!(s, "| | old | new |\n|---|---:|---:|");
    let _ = writeln!(
        s,
        "| coverage | {} | {} |",
        pct(c.coverage_percent.0),
        pct(c.coverage_percent.1)
    );
    let b = |v: Option<bool>| v.map_or("–".into(), |b| b.to_string());
    let _ = writeln!(
        s,
        "| realizable | {} | {} |",
        b(c.realizable.0),
        b(c.realizable.1)
    );
    let _ = writeln!(
        s,
        "| winning cells | {} | {} |",
        c.counts.old_states, c.counts.new_states
    );
    let _ = writeln!(
        s,
        "| entries | {} | {} |\n",
        c.counts.old_transitions, c.counts.new_transitions
    );
    if !c.winning_added.is_empty() {
        let _ = writeln!(s, "- now winning: {}", names_md(&c.winning_added));
    }
    if !c.winning_removed.is_empty() {
        let _ = writeln!(s, "- no longer winning: {}", names_md(&c.winning_removed));
    }
    let _ = writeln!(
        s,
        "- entries: {} added, {} removed, {} changed\n",
        c.entries_added.len(),
        c.entries_removed.len(),
        c.entries_changed.len()
    );
    if let Some(a) = &c.automaton {
        let _ = writeln!(s, "Automaton:\n");
        automaton_markdown(s, a);
    }
}

fn automaton_markdown(s: &mut String, a: &AutomatonDiff) {
    let _ = writeln!(s, "- states: {} → {}", a.states.0, a.states.1);
    if !a.head.is_empty() {
        let head: Vec<String> = a.head.iter().map(|h| code(h)).collect();
        let _ = writeln!(s, "- changed head fields: {}", head.join(", "));
    }
    if !a.transitions_added.is_empty() {
        let _ = writeln!(s, "- edges added: {}", names_md(&a.transitions_added));
    }
    if !a.transitions_removed.is_empty() {
        let _ = writeln!(s, "- edges removed: {}", names_md(&a.transitions_removed));
    }
    s.push('\n');
}

/// The report as JSON (every list in full), written to `w` as it is serialised.
pub fn write_json(r: &Report, w: &mut impl std::io::Write) -> std::io::Result<()> {
    serde_json::to_writer_pretty(&mut *w, r)?;
    w.write_all(b"\n")?;
    w.flush()
}

/// The report as JSON (every list in full).
pub fn json(r: &Report) -> String {
    let mut s = serde_json::to_string_pretty(r).unwrap_or_else(|_| "{}".into());
    s.push('\n');
    s
}
