//! What changed from one lowered system to another, said as the edit a user made: the entry
//! of a matrix (`mode `normal`: B[1,1] 1.5 → 1.6`, 1-based as written), the bound of a
//! region or a set (`region `comfort`: 20 <= T → 20.5 <= T`), a mode or region renamed
//! (same content, new name) rather than removed and added.
//!
//! Plain text on plain data: rows are compared as the files hold them (rounded to
//! [`super::FLOAT_DECIMALS`] places), so equal means written alike.

use super::{MatrixDoc, ModeDoc, Num, PolytopeDoc, RegionDoc, SystemDoc};

/// Changed entries of one matrix listed before `… N more`.
const ENTRY_LIMIT: usize = 6;

/// Two row normals are parallel (one bound moved) when their unit vectors agree this well.
const PARALLEL_TOL: f64 = 1e-9;

/// What changed from the system `old` to `new`, one phrase each (empty when they agree): the
/// name, the variable lists, the bounds of X, U, W, each mode's entries and domain, each
/// region's bounds; modes and regions renamed, added or removed.
pub fn system_changes(old: &SystemDoc, new: &SystemDoc) -> Vec<String> {
    let mut out = Vec::new();
    if old.name != new.name {
        out.push(format!("system `{}` renamed `{}`", old.name, new.name));
    }
    let lists = [
        (&old.state_variables, &new.state_variables, "state"),
        (&old.input_variables, &new.input_variables, "input"),
    ];
    for (a, b, what) in lists {
        if a != b {
            out.push(format!(
                "{what} variables: {} → {}",
                a.join(", "),
                b.join(", ")
            ));
        }
    }
    if old.disturbance_variables != new.disturbance_variables {
        let show = |v: &Option<Vec<String>>| v.as_ref().map_or("none".into(), |v| v.join(", "));
        out.push(format!(
            "disturbance variables: {} → {}",
            show(&old.disturbance_variables),
            show(&new.disturbance_variables)
        ));
    }
    let xs = &new.state_variables;
    set_change("the state set X", &old.x, &new.x, xs, &mut out);
    set_change(
        "the input set U",
        &old.u,
        &new.u,
        &new.input_variables,
        &mut out,
    );
    match (&old.w, &new.w) {
        (Some(a), Some(b)) => {
            let ws = new.disturbance_variables.clone().unwrap_or_default();
            set_change("the disturbance set W", a, b, &ws, &mut out);
        }
        (None, Some(_)) => out.push("the disturbance set W is new".into()),
        (Some(_), None) => out.push("the disturbance set W was removed".into()),
        (None, None) => {}
    }
    if old.discrete_input != new.discrete_input {
        out.push("the discrete input changed".into());
    }
    if old.sample != new.sample {
        out.push("the sampling period changed".into());
    }
    let mode_parts = |a: &ModeDoc, b: &ModeDoc| mode_changes(a, b, xs);
    named(
        &old.modes,
        &new.modes,
        "mode",
        |m| &m.name,
        mode_parts,
        &mut out,
    );
    let region_parts = |a: &RegionDoc, b: &RegionDoc| pieces_changes(&a.pieces, &b.pieces, xs);
    named(
        &old.regions,
        &new.regions,
        "region",
        |r| &r.name,
        region_parts,
        &mut out,
    );
    out
}

/// `what: OLD ROW → NEW ROW, …` when the polytope's rows differ.
fn set_change(
    what: &str,
    a: &PolytopeDoc,
    b: &PolytopeDoc,
    vars: &[String],
    out: &mut Vec<String>,
) {
    let parts = rows_changes(a, b, vars);
    if !parts.is_empty() {
        out.push(format!("{what}: {}", parts.join(", ")));
    }
}

/// The parts of a mode that changed: matrix entries, affine terms, domain bounds.
fn mode_changes(a: &ModeDoc, b: &ModeDoc, vars: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    matrix_changes("A", &a.a, &b.a, &mut out);
    matrix_changes("B", &a.b, &b.b, &mut out);
    match (&a.e, &b.e) {
        (Some(x), Some(y)) => matrix_changes("E", x, y, &mut out),
        (None, None) => {}
        _ => out.push("E changed".into()),
    }
    let col = |v: &[Num]| v.iter().map(|x| vec![*x]).collect::<MatrixDoc>();
    let mut f = Vec::new();
    matrix_changes("f", &col(&a.f), &col(&b.f), &mut f);
    // `f` is a vector: `f[2]`, not `f[2,1]`.
    out.extend(f.into_iter().map(|s| s.replace(",1]", "]")));
    let dom = rows_changes(&a.domain, &b.domain, vars);
    if !dom.is_empty() {
        out.push(format!("domain {}", dom.join(", ")));
    }
    if a.when != b.when {
        let show = |w: &Option<String>| w.clone().unwrap_or_else(|| "every value".into());
        out.push(format!("when {} → {}", show(&a.when), show(&b.when)));
    }
    // As written: a file holds the rounded numbers, the model the exact ones.
    let same_form = match (&a.continuous, &b.continuous) {
        (Some(x), Some(y)) => {
            let mut d = Vec::new();
            matrix_changes("A", &x.a, &y.a, &mut d);
            matrix_changes("B", &x.b, &y.b, &mut d);
            match (&x.e, &y.e) {
                (Some(p), Some(q)) => matrix_changes("E", p, q, &mut d),
                (None, None) => {}
                _ => d.push(String::new()),
            }
            matrix_changes("f", &col(&x.f), &col(&y.f), &mut d);
            d.is_empty()
        }
        (None, None) => true,
        _ => false,
    };
    if !same_form {
        out.push("continuous form changed".into());
    }
    out
}

/// `M[i,j] old → new` for each entry that differs (1-based), or the shapes when they differ.
fn matrix_changes(name: &str, a: &MatrixDoc, b: &MatrixDoc, out: &mut Vec<String>) {
    let shape = |m: &MatrixDoc| (m.len(), m.first().map_or(0, Vec::len));
    if shape(a) != shape(b) {
        let (ra, ca) = shape(a);
        let (rb, cb) = shape(b);
        out.push(format!("{name} {ra}×{ca} → {rb}×{cb}"));
        return;
    }
    let mut diffs = Vec::new();
    for (i, (ra, rb)) in a.iter().zip(b).enumerate() {
        for (j, (x, y)) in ra.iter().zip(rb).enumerate() {
            if x.rounded() != y.rounded() {
                diffs.push(format!(
                    "{name}[{},{}] {} → {}",
                    i + 1,
                    j + 1,
                    number(x.0),
                    number(y.0)
                ));
            }
        }
    }
    let more = diffs.len().saturating_sub(ENTRY_LIMIT);
    diffs.truncate(ENTRY_LIMIT);
    if more > 0 {
        diffs.push(format!("… {more} more entries of {name}"));
    }
    out.extend(diffs);
}

/// The changes of a region's pieces, matched by position: each piece's rows, then pieces
/// added or removed.
fn pieces_changes(a: &[PolytopeDoc], b: &[PolytopeDoc], vars: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let many = a.len() > 1 || b.len() > 1;
    for (k, (pa, pb)) in a.iter().zip(b).enumerate() {
        let rows = rows_changes(pa, pb, vars);
        if rows.is_empty() {
            continue;
        }
        let text = rows.join(", ");
        out.push(if many {
            format!("piece {}: {text}", k + 1)
        } else {
            text
        });
    }
    for (k, p) in b.iter().enumerate().skip(a.len()) {
        out.push(format!("piece {} added: {}", k + 1, polytope_text(p, vars)));
    }
    for (k, p) in a.iter().enumerate().skip(b.len()) {
        out.push(format!(
            "piece {} removed: {}",
            k + 1,
            polytope_text(p, vars)
        ));
    }
    out
}

/// A polytope as its inequalities, `{ 0 <= x1, x1 <= 3 }`.
pub fn polytope_text(p: &PolytopeDoc, vars: &[String]) -> String {
    let rows: Vec<String> =
        p.a.iter()
            .zip(&p.b)
            .map(|(a, b)| row_text(a, b.0, vars))
            .collect();
    format!("{{ {} }}", rows.join(", "))
}

/// The rows of `b` against those of `a`: equal rows are unchanged; a row whose normal is
/// parallel to a remaining one of `a` is that bound moved (`20 <= T → 20.5 <= T`); the rest
/// are rows added (`+ ROW`) or dropped (`− ROW`).
fn rows_changes(a: &PolytopeDoc, b: &PolytopeDoc, vars: &[String]) -> Vec<String> {
    let rows = |p: &PolytopeDoc| -> Vec<(Vec<f64>, f64)> {
        p.a.iter()
            .zip(&p.b)
            .map(|(r, c)| (r.iter().map(|x| x.rounded()).collect(), c.rounded()))
            .collect()
    };
    let (mut ra, mut rb) = (rows(a), rows(b));
    // Equal rows first, so that a moved bound pairs with its own old row.
    ra.retain(|r| match rb.iter().position(|s| s == r) {
        Some(i) => {
            rb.remove(i);
            false
        }
        None => true,
    });
    let mut out = Vec::new();
    let mut added = Vec::new();
    for r in rb {
        match ra.iter().position(|s| parallel(&s.0, &r.0)) {
            Some(i) => {
                let s = ra.remove(i);
                out.push(format!(
                    "{} → {}",
                    row_text_f(&s.0, s.1, vars),
                    row_text_f(&r.0, r.1, vars)
                ));
            }
            None => added.push(format!("+ {}", row_text_f(&r.0, r.1, vars))),
        }
    }
    out.extend(added);
    out.extend(
        ra.iter()
            .map(|s| format!("− {}", row_text_f(&s.0, s.1, vars))),
    );
    out
}

/// The unit normals of `a` and `b` agree (to [`PARALLEL_TOL`]).
fn parallel(a: &[f64], b: &[f64]) -> bool {
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let (na, nb) = (norm(a), norm(b));
    if na == 0.0 || nb == 0.0 || a.len() != b.len() {
        return false;
    }
    a.iter()
        .zip(b)
        .all(|(x, y)| (x / na - y / nb).abs() <= PARALLEL_TOL)
}

fn row_text(a: &[Num], b: f64, vars: &[String]) -> String {
    let a: Vec<f64> = a.iter().map(|x| x.rounded()).collect();
    row_text_f(&a, b, vars)
}

/// A row `a·x <= b` as a user writes it: `x1 <= 3`, `20 <= T` (for `-T <= -20`),
/// `x1 + x2 <= 0`, `x1 - 2 x2 >= 1.5` (for a row whose coefficients are all negative).
pub fn row_text_f(a: &[f64], b: f64, vars: &[String]) -> String {
    let var = |i: usize| {
        vars.get(i)
            .cloned()
            .unwrap_or_else(|| format!("x{}", i + 1))
    };
    let nz: Vec<usize> = (0..a.len()).filter(|&i| a[i] != 0.0).collect();
    match nz.as_slice() {
        [] => format!("0 <= {}", number(b)),
        &[i] if a[i] > 0.0 => format!("{} <= {}", var(i), number(b / a[i])),
        &[i] => format!("{} <= {}", number(b / a[i]), var(i)),
        _ => {
            // All negative: flip to `>=`, which is how such a row is written.
            let flip = nz.iter().all(|&i| a[i] < 0.0);
            let s = if flip { -1.0 } else { 1.0 };
            let mut text = String::new();
            for (k, &i) in nz.iter().enumerate() {
                let c = s * a[i];
                let mag = c.abs();
                let sign = match (k, c < 0.0) {
                    (0, true) => "-",
                    (0, false) => "",
                    (_, true) => " - ",
                    (_, false) => " + ",
                };
                let coef = if mag == 1.0 {
                    String::new()
                } else {
                    format!("{} ", number(mag))
                };
                text.push_str(&format!("{sign}{coef}{}", var(i)));
            }
            let op = if flip { ">=" } else { "<=" };
            format!("{text} {op} {}", number(s * b))
        }
    }
}

/// A float as the files write it (rounded to their decimals; `3`, not `3.0`).
pub fn number(x: f64) -> String {
    let r = Num(x).rounded();
    format!("{r}")
}

/// The differences of named items (modes, regions): renamed (an item only in `old` and one
/// only in `new` with the same content), added, removed, and for each kept one the parts
/// that changed (`parts`).
fn named<T: PartialEq>(
    old: &[T],
    new: &[T],
    what: &str,
    name: impl Fn(&T) -> &String,
    parts: impl Fn(&T, &T) -> Vec<String>,
    out: &mut Vec<String>,
) {
    let gone: Vec<&T> = old
        .iter()
        .filter(|o| !new.iter().any(|m| name(m) == name(o)))
        .collect();
    let mut renamed_from: Vec<&String> = Vec::new();
    for m in new {
        match old.iter().find(|o| name(o) == name(m)) {
            Some(o) => {
                let changed = parts(o, m);
                if !changed.is_empty() {
                    out.push(format!("{what} `{}`: {}", name(m), changed.join(", ")));
                }
            }
            None => {
                // Same content under another name: a rename, not a removal and an addition.
                let twin = gone
                    .iter()
                    .find(|o| !renamed_from.contains(&name(o)) && parts(o, m).is_empty());
                match twin {
                    Some(o) => {
                        renamed_from.push(name(o));
                        out.push(format!("{what} `{}` renamed `{}`", name(o), name(m)));
                    }
                    None => out.push(format!("{what} `{}` is new", name(m))),
                }
            }
        }
    }
    for o in gone {
        if !renamed_from.contains(&name(o)) {
            out.push(format!("{what} `{}` was removed", name(o)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(a: &[&[f64]], b: &[f64]) -> PolytopeDoc {
        PolytopeDoc {
            a: a.iter()
                .map(|r| r.iter().map(|x| Num(*x)).collect())
                .collect(),
            b: b.iter().map(|x| Num(*x)).collect(),
        }
    }

    fn vars() -> Vec<String> {
        vec!["T".into(), "h".into()]
    }

    #[test]
    fn rows_read_as_written() {
        let v = vars();
        assert_eq!(row_text_f(&[-1.0, 0.0], -20.0, &v), "20 <= T");
        assert_eq!(row_text_f(&[2.0, 0.0], 3.0, &v), "T <= 1.5");
        assert_eq!(row_text_f(&[1.0, 1.0], 0.0, &v), "T + h <= 0");
        assert_eq!(row_text_f(&[-1.0, -1.0], 0.0, &v), "T + h >= 0");
        assert_eq!(row_text_f(&[1.0, -2.0], 1.5, &v), "T - 2 h <= 1.5");
    }

    #[test]
    fn a_moved_bound_is_one_change_and_the_rest_is_quiet() {
        let v = vars();
        let a = poly(&[&[-1.0, 0.0], &[1.0, 0.0]], &[-20.0, 24.0]);
        let b = poly(&[&[-1.0, 0.0], &[1.0, 0.0]], &[-20.5, 24.0]);
        assert_eq!(rows_changes(&a, &b, &v), vec!["20 <= T → 20.5 <= T"]);
        let c = poly(&[&[1.0, 0.0], &[0.0, 1.0]], &[24.0, 1.0]);
        assert_eq!(rows_changes(&a, &c, &v), vec!["+ h <= 1", "− 20 <= T"]);
        assert!(rows_changes(&a, &a, &v).is_empty());
    }

    #[test]
    fn matrix_entries_are_one_based() {
        let m = |x: f64| vec![vec![Num(1.0), Num(0.0)], vec![Num(0.0), Num(x)]];
        let mut out = Vec::new();
        matrix_changes("B", &m(1.5), &m(1.6), &mut out);
        assert_eq!(out, vec!["B[2,2] 1.5 → 1.6"]);
    }

    #[test]
    fn same_content_under_a_new_name_is_a_rename() {
        let r = |name: &str, b: f64| RegionDoc {
            name: name.into(),
            pieces: vec![poly(&[&[1.0, 0.0]], &[b])],
        };
        let mut out = Vec::new();
        let parts = |a: &RegionDoc, b: &RegionDoc| pieces_changes(&a.pieces, &b.pieces, &vars());
        named(
            &[r("a", 1.0), r("c", 3.0)],
            &[r("b", 1.0), r("d", 4.0)],
            "region",
            |x| &x.name,
            parts,
            &mut out,
        );
        assert_eq!(
            out,
            vec![
                "region `a` renamed `b`",
                "region `d` is new",
                "region `c` was removed"
            ]
        );
    }
}
