//! X_0 and the bookkeeping of a cover: the panes of the modes (one per value of a discrete
//! input), the canonical cut by the regions' pieces, the cells' stable names and their
//! canonical numbering.

use super::*;

pub(in crate::abstraction) fn item<B: Backend>(
    b: &B,
    c: B::C,
    mode: usize,
    labels: Vec<usize>,
) -> Item<B::C> {
    let (lo, hi) = b.bbox(&c);
    let key = b.key(&c);
    Item {
        c,
        name: String::new(),
        mode,
        alts: Vec::new(),
        labels,
        lo,
        hi,
        key,
    }
}

/// The pieces of X on which one mode per value of the discrete input applies: each a
/// nonempty intersection of one domain per value, with those modes (without a discrete
/// input, each mode's domain with that mode alone).
pub(super) fn panes<B: Backend>(b: &B, sys: &System) -> GResult<Vec<(B::C, Vec<usize>)>> {
    let Some(sw) = &sys.switch else {
        let mut out = Vec::new();
        for i in 0..sys.modes.len() {
            if let Some(c) = b.mode_cell(i)? {
                out.push((c, vec![i]));
            }
        }
        return Ok(out);
    };
    let of =
        |v: usize| (0..sys.modes.len()).filter(move |&i| sys.modes[i].when.is_none_or(|w| w == v));
    let mut out: Vec<(B::C, Vec<usize>)> = Vec::new();
    for i in of(0) {
        if let Some(c) = b.mode_cell(i)? {
            out.push((c, vec![i]));
        }
    }
    for v in 1..sw.values.len() {
        let mut next = Vec::new();
        for (c, alts) in &out {
            for i in of(v) {
                if let Some(p) = b.clip(c, &sys.modes[i].domain.half_spaces())? {
                    let mut a = alts.clone();
                    a.push(i);
                    next.push((p, a));
                }
            }
        }
        out = next;
    }
    Ok(out)
}

/// X_0: the mode domains in X (with a discrete input, the pieces where one mode per value
/// applies), cut canonically by every convex piece of every region.
pub(in crate::abstraction) fn initial_cover<B: Backend>(
    b: &B,
    sys: &System,
) -> GResult<Vec<Item<B::C>>> {
    let switched = sys.switch.is_some();
    // Each piece with its first mode and, with a discrete input, its mode per value.
    pub(super) type Modes = (usize, Vec<usize>);
    let mut cells: Vec<(B::C, Modes)> = Vec::new();
    for (c, alts) in panes(b, sys)? {
        let mode = alts.first().copied().unwrap_or_default();
        cells.push((c, (mode, alts)));
    }
    for region in &sys.regions {
        for piece in &region.pieces {
            let rows = piece.half_spaces();
            let mut next = Vec::with_capacity(cells.len());
            for (p, mode) in cells {
                match b.clip(&p, &rows)? {
                    None => next.push((p, mode)),
                    Some(_) if b.inside(&p, piece)? => next.push((p, mode)),
                    Some(inside) => {
                        next.push((inside, mode.clone()));
                        for k in 0..rows.len() {
                            let mut cut: Vec<HalfSpace> = rows[..k].to_vec();
                            let HalfSpace { a, b: c } = &rows[k];
                            cut.push(HalfSpace::new(a.iter().map(|v| -v).collect(), -c));
                            if let Some(q) = b.clip(&p, &cut)? {
                                next.push((q, mode.clone()));
                            }
                        }
                    }
                }
            }
            cells = next;
        }
    }
    let mut out = Vec::with_capacity(cells.len());
    for (c, (mode, alts)) in cells {
        let mut labels = Vec::new();
        for (ri, region) in sys.regions.iter().enumerate() {
            let mut inside = false;
            for piece in &region.pieces {
                if b.inside(&c, piece)? {
                    inside = true;
                    break;
                }
            }
            if inside {
                labels.push(ri);
            }
        }
        let mut it = item(b, c, mode, labels);
        if switched {
            it.alts = alts;
        }
        out.push(it);
    }
    Ok(out)
}

/// The namer of a system's cells ([`names::Namer`]): its grid comes from X's bounding box.
pub(in crate::abstraction) fn namer(sys: &System) -> GResult<names::Namer> {
    let bb = sys.x.bounding_box()?;
    Ok(names::Namer::new(bb.lo.as_slice(), bb.hi.as_slice()))
}

/// Names cells after themselves (docs/formats.md, "State names"): `MODE{R1,…}/hash` of
/// their mode, labels and vertices, made unique among the given cells.
pub(in crate::abstraction) fn name_cells<B: Backend>(
    b: &B,
    cells: &mut [Item<B::C>],
    sys: &System,
    namer: &names::Namer,
) -> GResult<()> {
    let named: Vec<String> = cells
        .par_iter()
        .map(|it| Ok(namer.name(&group(it, sys), &b.vertices(&it.c)?)))
        .collect::<GResult<_>>()?;
    let unique = {
        let pairs: Vec<(String, &[i64])> = named
            .into_iter()
            .zip(cells.iter())
            .map(|(n, it)| (n, it.key.as_slice()))
            .collect();
        names::make_unique(&pairs)
    };
    for (it, name) in cells.iter_mut().zip(unique) {
        it.name = name;
    }
    Ok(())
}

/// A cell's group: `MODE{R1,R2}` (the modes of a discrete input joined by `+`).
pub(in crate::abstraction) fn group<C>(it: &Item<C>, sys: &System) -> String {
    let regions: Vec<&str> = it
        .labels
        .iter()
        .map(|&r| sys.regions[r].name.as_str())
        .collect();
    let modes: Vec<&str> = it
        .choices()
        .iter()
        .map(|&(_, m)| sys.modes[m].name.as_str())
        .collect();
    names::group_name(&modes.join("+"), &regions)
}

/// The canonical numbering: by mode, then the lower corner, the upper corner and the vertex
/// key of the cell, all on the comparison grid.
pub(super) fn sort_items<C: Send>(items: &mut [Item<C>], grid: f64) {
    items.par_sort_by_cached_key(|it| sort_key(it, grid));
}

/// The key of the canonical numbering ([`sort_items`]).
pub(in crate::abstraction) fn sort_key<C>(it: &Item<C>, grid: f64) -> Vec<i64> {
    let mut k: Vec<i64> = Vec::with_capacity(1 + 2 * it.lo.len() + it.key.len());
    k.push(it.mode as i64);
    k.extend(it.lo.iter().map(|v| quant(*v, grid)));
    k.extend(it.hi.iter().map(|v| quant(*v, grid)));
    k.extend(it.key.iter().cloned());
    k
}
