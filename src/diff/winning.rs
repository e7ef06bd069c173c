//! What an edit did to a controller's winning set, computed on the geometry rather than on
//! names: the winning cells of each side (a cell wins when its initial product state has an
//! entry: `game`, the entry of `(cell, δ(q0, L(cell)))`; `paper`, the cell's entry) are
//! matched by their polytopes, so a cell renamed but unchanged is no change, and the area
//! gained (`W_new \ W_old`) and lost (`W_old \ W_new`) is measured exactly per mode and per
//! region.
//!
//! Exact for 1-D and 2-D systems, on the planar kernel (`polytope::polygon`: a 1-D cell is
//! the strip `[lo, hi] × [0, 1]`, whose area is its length): each cell is clipped by the
//! complements of the other side's overlapping cells, one half-plane at a time, so the pieces
//! are disjoint and their areas add. Above two state dimensions the volumes are not computed
//! (`method` says so); the cells matched by geometry are still counted.

use crate::document::{CellDoc, ControllerDoc, PolytopeDoc, StateRef, SystemDoc, SEMANTICS_PAPER};
use crate::polytope::polygon::{Polygon, P2, PLANAR_EPS};
use crate::polytope::{HalfPlane, HalfSpace};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};

/// Quantum of the geometric key of a cell: vertices equal to this many decimals are one.
const KEY_DECIMALS: i32 = 7;

/// Gained or lost shares below this many percent of vol X are clipping noise, reported as 0.
const NOISE_PERCENT: f64 = 1e-9;

/// Gained and lost volume, in percent of vol X.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct GainLoss {
    /// vol(part of W_new outside W_old) / vol X, in percent.
    pub gained_percent: f64,
    /// vol(part of W_old outside W_new) / vol X, in percent.
    pub lost_percent: f64,
}

/// The change of a winning set, by geometry.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct WinningDelta {
    /// `"exact"` (1-D, 2-D: planar clipping), or why the volumes were not computed.
    pub method: String,
    /// Over X.
    pub total: GainLoss,
    /// Per mode, of the cells of that mode (modes without change left out).
    pub by_mode: BTreeMap<String, GainLoss>,
    /// Per region, of the part inside it — gained in NEW's region, lost in OLD's (regions
    /// without change left out).
    pub by_region: BTreeMap<String, GainLoss>,
    /// Winning cells on both sides with the same polytope and mode.
    pub cells_kept: usize,
    /// Of those, the ones whose name differs (renamed, not changed).
    pub cells_renamed: usize,
    /// Winning cells of NEW with no identical cell in OLD.
    pub cells_new: usize,
    /// Winning cells of OLD with no identical cell in NEW.
    pub cells_gone: usize,
}

/// A winning cell: its name, mode, and polygon (1-D lifted to a strip), if planar.
struct Cell<'a> {
    doc: &'a CellDoc,
    poly: Option<Polygon>,
    key: Vec<i64>,
}

impl<'a> Cell<'a> {
    /// The cell with its polygon (1-D, 2-D) and its key: the polygon's vertices, or above
    /// 2-D its rows.
    fn new(doc: &'a CellDoc, dim: usize, eps: f64) -> Cell<'a> {
        let rows = PolytopeDoc {
            a: doc.a.clone(),
            b: doc.b.clone(),
        };
        let poly = (dim <= 2).then(|| polygon_of(&rows, dim, eps)).flatten();
        let key = poly.as_ref().map_or_else(|| key_of_rows(doc), key_of);
        Cell { doc, poly, key }
    }
}

/// The winning cells of a controller (see the module doc).
fn winning(c: &ControllerDoc) -> Vec<&CellDoc> {
    let Some(cells) = &c.cells else {
        return Vec::new();
    };
    let entries: BTreeSet<(&str, usize)> = c
        .entries
        .iter()
        .filter_map(|e| match &e.state {
            StateRef::Name(n) => Some((n.as_str(), e.q)),
            StateRef::Index(_) => None,
        })
        .collect();
    let any: BTreeSet<&str> = entries.iter().map(|(n, _)| *n).collect();
    let q0 = c.automaton.initial.first().copied();
    cells
        .iter()
        .filter(|cell| {
            if c.semantics == SEMANTICS_PAPER {
                return any.contains(cell.name.as_str());
            }
            let Some(q) = q0.and_then(|q| step(c, q, &cell.labels)) else {
                return false;
            };
            entries.contains(&(cell.name.as_str(), q))
        })
        .collect()
}

/// δ(q, L): the target of the edge from `q` whose guard the label set satisfies.
fn step(c: &ControllerDoc, q: usize, labels: &[String]) -> Option<usize> {
    let holds = |lit: &String| match lit.strip_prefix('!') {
        Some(p) => !labels.contains(&p.to_string()),
        None => labels.contains(lit),
    };
    c.automaton
        .transitions
        .iter()
        .find(|t| t.from == q && t.guard.iter().any(|conj| conj.iter().all(holds)))
        .map(|t| t.to)
}

/// The rows of a polytope document in the plane (a 1-D row `a x <= b` as `(a, 0)`).
fn rows2(a: &[Vec<f64>], b: &[f64]) -> Vec<HalfPlane> {
    a.iter()
        .zip(b)
        .map(|(r, c)| {
            HalfSpace::new(
                [
                    r.first().copied().unwrap_or(0.0),
                    r.get(1).copied().unwrap_or(0.0),
                ],
                *c,
            )
        })
        .collect()
}

/// The strip `0 <= y <= 1` that lifts a 1-D set to the plane.
const STRIP: [HalfPlane; 2] = [
    HalfSpace::new([0.0, 1.0], 1.0),
    HalfSpace::new([0.0, -1.0], 0.0),
];

/// The rows of a polytope of the system in the plane (a 1-D one lifted to the strip).
fn plane_rows(p: &PolytopeDoc, dim: usize) -> Vec<HalfPlane> {
    let (a, b) = p.rows();
    let mut rows = rows2(&a, &b);
    if dim == 1 {
        rows.extend(STRIP);
    }
    rows
}

fn polygon_of(p: &PolytopeDoc, dim: usize, eps: f64) -> Option<Polygon> {
    Polygon::from_rows(&plane_rows(p, dim), eps)
}

/// The key of a polygon: its vertices, quantised and sorted (independent of redundant rows).
fn key_of(p: &Polygon) -> Vec<i64> {
    let q = 10f64.powi(KEY_DECIMALS);
    let mut v: Vec<[i64; 2]> =
        p.v.iter()
            .map(|x| [(x[0] * q).round() as i64, (x[1] * q).round() as i64])
            .collect();
    v.sort();
    v.into_iter().flatten().collect()
}

/// The key of a cell above 2-D: its rows normalised to unit normals, quantised, sorted.
fn key_of_rows(c: &CellDoc) -> Vec<i64> {
    let q = 10f64.powi(KEY_DECIMALS);
    let mut rows: Vec<Vec<i64>> =
        c.a.iter()
            .zip(&c.b)
            .map(|(r, b)| {
                let n = r
                    .iter()
                    .map(|x| x.0 * x.0)
                    .sum::<f64>()
                    .sqrt()
                    .max(f64::MIN_POSITIVE);
                r.iter()
                    .map(|x| x.0)
                    .chain([b.0])
                    .map(|x| (x / n * q).round() as i64)
                    .collect()
            })
            .collect();
    rows.sort();
    rows.dedup();
    rows.concat()
}

/// `p \ q` for a convex `q` given by rows: disjoint convex pieces (`p` clipped by each of
/// `q`'s complements in turn, inside the rows before it).
fn subtract(p: &Polygon, q: &[HalfPlane], eps: f64, area_tol: f64) -> Vec<Polygon> {
    let mut out = Vec::new();
    let mut inside = p.clone();
    for &HalfSpace { a, b } in q {
        let outside = inside.clip([-a[0], -a[1]], -b, eps);
        if outside.area() > area_tol {
            out.push(outside);
        }
        inside = inside.clip(a, b, eps);
        if inside.area() <= area_tol {
            break;
        }
    }
    out
}

fn bbox(p: &Polygon) -> (P2, P2) {
    p.bbox()
}

fn apart(a: (P2, P2), b: (P2, P2), eps: f64) -> bool {
    a.1[0] < b.0[0] - eps || b.1[0] < a.0[0] - eps || a.1[1] < b.0[1] - eps || b.1[1] < a.0[1] - eps
}

/// The disjoint pieces of `∪ mine \ ∪ theirs` (cells identical to one of `theirs` skipped:
/// they lie inside it), each with the mode of the cell it came from.
fn only_in<'a>(
    mine: &[Cell<'a>],
    theirs: &[Cell<'a>],
    eps: f64,
    area_tol: f64,
) -> Vec<(&'a str, Polygon)> {
    let keys: BTreeSet<(&str, &[i64])> = theirs
        .iter()
        .map(|c| (c.doc.mode.as_str(), c.key.as_slice()))
        .collect();
    let boxed = |cs: &[Cell<'a>]| -> Vec<(Polygon, (P2, P2))> {
        cs.iter()
            .filter_map(|c| c.poly.clone())
            .map(|p| {
                let b = bbox(&p);
                (p, b)
            })
            .collect()
    };
    let theirs_b = boxed(theirs);
    let mut done: Vec<(Polygon, (P2, P2))> = Vec::new();
    let mut out = Vec::new();
    for c in mine {
        let Some(p) = &c.poly else { continue };
        if keys.contains(&(c.doc.mode.as_str(), c.key.as_slice())) {
            continue;
        }
        let bp = bbox(p);
        let mut pieces = vec![p.clone()];
        // Minus the other side, and minus this side's cells already counted (covers overlap).
        for (q, bq) in theirs_b.iter().chain(done.iter()) {
            if apart(bp, *bq, eps) {
                continue;
            }
            let rows = q.rows();
            pieces = pieces
                .iter()
                .flat_map(|x| subtract(x, &rows, eps, area_tol))
                .collect();
            if pieces.is_empty() {
                break;
            }
        }
        out.extend(pieces.into_iter().map(|x| (c.doc.mode.as_str(), x)));
        done.push((p.clone(), bp));
    }
    out
}

/// The area of the pieces inside a region (the union of its pieces, made disjoint first).
fn area_in(pieces: &[(&str, Polygon)], region: &[Vec<HalfPlane>], eps: f64, area_tol: f64) -> f64 {
    let mut total = 0.0;
    for (_, p) in pieces {
        let mut rest = vec![p.clone()];
        for rows in region {
            let mut inside_area = 0.0;
            let mut next = Vec::new();
            for x in &rest {
                let mut inside = x.clone();
                for &HalfSpace { a, b } in rows {
                    inside = inside.clip(a, b, eps);
                }
                inside_area += inside.area();
                next.extend(subtract(x, rows, eps, area_tol));
            }
            total += inside_area;
            rest = next;
        }
    }
    total
}

/// What both sides' comparison needs: the dimension, the tolerances, the winning cells of each
/// side and X as a polygon (when planar).
struct Setup<'a> {
    model: &'a SystemDoc,
    dim: usize,
    eps: f64,
    area_tol: f64,
    ca: Vec<Cell<'a>>,
    cb: Vec<Cell<'a>>,
    x: Option<Polygon>,
}

fn setup<'a>(old: &'a ControllerDoc, new: &'a ControllerDoc) -> Option<Setup<'a>> {
    let model = new.model.as_ref()?;
    let dim = model.state_variables.len();
    let (xa, xb) = model.x.rows();
    let scale = xb
        .iter()
        .zip(&xa)
        .map(|(b, a)| {
            b.abs()
                / a.iter()
                    .map(|x| x.abs())
                    .fold(0.0, f64::max)
                    .max(f64::MIN_POSITIVE)
        })
        .fold(1.0, f64::max);
    let eps = PLANAR_EPS * scale;
    let cells = |w: Vec<&'a CellDoc>| -> Vec<Cell<'a>> {
        w.into_iter().map(|c| Cell::new(c, dim, eps)).collect()
    };
    let x = (dim <= 2).then(|| polygon_of(&model.x, dim, eps)).flatten();
    Some(Setup {
        model,
        dim,
        eps,
        area_tol: eps * scale,
        ca: cells(winning(old)),
        cb: cells(winning(new)),
        x,
    })
}

/// The pieces of a winning set's change (1-D and 2-D): disjoint polygons of the plane (a 1-D
/// piece lifted to its strip `[lo, hi] × [0, 1]`), each with the mode of its cell.
#[derive(Debug, Clone)]
pub struct Pieces {
    /// The state dimension (1 or 2).
    pub dim: usize,
    /// The area of X (of its strip in 1-D).
    pub vol_x: f64,
    /// `W_new \ W_old`.
    pub gained: Vec<(String, Polygon)>,
    /// `W_old \ W_new`.
    pub lost: Vec<(String, Polygon)>,
}

impl Pieces {
    /// The area gained.
    pub fn gained_area(&self) -> f64 {
        self.gained.iter().map(|(_, p)| p.area()).sum()
    }
    /// The area lost.
    pub fn lost_area(&self) -> f64 {
        self.lost.iter().map(|(_, p)| p.area()).sum()
    }
}

/// The pieces gained and lost from `old` to `new`, or `None` above two dimensions or without
/// the cells and model (the geometry [`winning_delta`] measures).
pub fn pieces(old: &ControllerDoc, new: &ControllerDoc) -> Option<Pieces> {
    let s = setup(old, new)?;
    let x = s.x.as_ref()?;
    let own = |ps: Vec<(&str, Polygon)>| -> Vec<(String, Polygon)> {
        ps.into_iter().map(|(m, p)| (m.to_string(), p)).collect()
    };
    Some(Pieces {
        dim: s.dim,
        vol_x: x.area(),
        gained: own(only_in(&s.cb, &s.ca, s.eps, s.area_tol)),
        lost: own(only_in(&s.ca, &s.cb, s.eps, s.area_tol)),
    })
}

/// The rank of each cell's initial product state (by the replay's rule, as `winning`
/// decides who wins), `None` where it loses: the colours of a picture.
pub fn initial_ranks(c: &ControllerDoc) -> Vec<Option<usize>> {
    let Some(cells) = &c.cells else {
        return Vec::new();
    };
    let mut best: BTreeMap<(&str, usize), usize> = BTreeMap::new();
    let mut any: BTreeMap<&str, usize> = BTreeMap::new();
    for e in &c.entries {
        if let StateRef::Name(n) = &e.state {
            best.insert((n.as_str(), e.q), e.rank);
            let r = any.entry(n.as_str()).or_insert(e.rank);
            *r = (*r).min(e.rank);
        }
    }
    let q0 = c.automaton.initial.first().copied();
    cells
        .iter()
        .map(|cell| {
            if c.semantics == SEMANTICS_PAPER {
                return any.get(cell.name.as_str()).copied();
            }
            let q = step(c, q0?, &cell.labels)?;
            best.get(&(cell.name.as_str(), q)).copied()
        })
        .collect()
}

/// The winning set's change from `old` to `new` (both with their cells and model).
pub fn winning_delta<'a>(old: &'a ControllerDoc, new: &'a ControllerDoc) -> Option<WinningDelta> {
    let Setup {
        model,
        dim,
        eps,
        area_tol,
        ca,
        cb,
        x,
    } = setup(old, new)?;
    let mut d = WinningDelta::default();
    let index = |cs: &[Cell]| -> BTreeMap<(String, Vec<i64>), String> {
        cs.iter()
            .map(|c| ((c.doc.mode.clone(), c.key.clone()), c.doc.name.clone()))
            .collect()
    };
    let (ia, ib) = (index(&ca), index(&cb));
    for (k, name) in &ib {
        match ia.get(k) {
            Some(n) => {
                d.cells_kept += 1;
                if n != name {
                    d.cells_renamed += 1;
                }
            }
            None => d.cells_new += 1,
        }
    }
    d.cells_gone = ia.keys().filter(|k| !ib.contains_key(*k)).count();
    if dim > 2 {
        d.method = format!("not computed ({dim} state dimensions; exact for 1-D and 2-D)");
        return Some(d);
    }
    let vol_x = x?.area();
    if vol_x <= 0.0 {
        return None;
    }
    let gained = only_in(&cb, &ca, eps, area_tol);
    let lost = only_in(&ca, &cb, eps, area_tol);
    let pct = |a: f64| {
        let p = a / vol_x * 100.0;
        if p < NOISE_PERCENT {
            0.0
        } else {
            p
        }
    };
    let sum = |ps: &[(&str, Polygon)]| ps.iter().map(|(_, p)| p.area()).sum::<f64>();
    d.method = "exact".into();
    d.total = GainLoss {
        gained_percent: pct(sum(&gained)),
        lost_percent: pct(sum(&lost)),
    };
    for m in &model.modes {
        let of = |ps: &[(&str, Polygon)]| {
            pct(ps
                .iter()
                .filter(|(k, _)| *k == m.name)
                .map(|(_, p)| p.area())
                .sum())
        };
        let g = GainLoss {
            gained_percent: of(&gained),
            lost_percent: of(&lost),
        };
        if g != GainLoss::default() {
            d.by_mode.insert(m.name.clone(), g);
        }
    }
    // Gained area lies in NEW's regions, lost area in OLD's (a region may have moved).
    let old_model = old.model.as_ref().unwrap_or(model);
    let rows_of = |r: &crate::document::RegionDoc| -> Vec<Vec<HalfPlane>> {
        r.pieces.iter().map(|p| plane_rows(p, dim)).collect()
    };
    let names: BTreeSet<&String> = model
        .regions
        .iter()
        .chain(&old_model.regions)
        .map(|r| &r.name)
        .collect();
    for name in names {
        let area = |m: &crate::document::SystemDoc, pieces: &[(&str, Polygon)]| {
            m.regions
                .iter()
                .find(|r| &r.name == name)
                .map_or(0.0, |r| pct(area_in(pieces, &rows_of(r), eps, area_tol)))
        };
        let g = GainLoss {
            gained_percent: area(model, &gained),
            lost_percent: area(old_model, &lost),
        };
        if g != GainLoss::default() {
            d.by_region.insert(name.clone(), g);
        }
    }
    Some(d)
}
