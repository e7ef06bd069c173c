//! The deduplication of candidate vertices: points within [`VERTEX_MERGE_TOL`] × scale are
//! one, and the kept ones are sorted lexicographically (the order of a [`VPoly`]'s vertices).

use super::*;

/// The distinct points of a list (within [`VERTEX_MERGE_TOL`] × scale), sorted.
pub(super) fn dedup_points(mut pts: Points, s: f64) -> Points {
    let mut out = Points::new(pts.dim());
    dedup_into(&mut pts, s, 0, &mut Default::default(), &mut out);
    out
}

/// `inf_dist(x, y) <= tol`, stopping at the first coordinate that differs by more (a NaN
/// difference counts as none, as in [`inf_dist`]).
pub(super) fn within(x: &[f64], y: &[f64], tol: f64) -> bool {
    // (from the last coordinate: the first ones of a lifted set, the inputs, repeat)
    let over = |d: f64| d.partial_cmp(&tol) == Some(std::cmp::Ordering::Greater);
    x.iter().zip(y).rev().all(|(a, b)| !over((a - b).abs()))
}

/// [`dedup_points`] of `pts` (whose `-0.0`s it makes `0.0`) into `out`, with `bufs` for the
/// indices. The points are sorted by their first coordinate (stably), a point within the
/// tolerance of one kept before it is dropped, and the kept ones are sorted lexicographically.
///
/// `old`: the first `old` points are sorted lexicographically and pairwise farther apart than
/// the tolerance (the vertices a clip keeps), so one of them is only compared with the kept
/// others, and both sorts only sort the others and merge: the result is the same (the kept
/// points are distinct, so their lexicographic order is one), and a clip's few new points
/// are most of the work.
pub(super) fn dedup_into(
    pts: &mut Points,
    s: f64,
    old: usize,
    bufs: &mut [Vec<usize>; 3],
    out: &mut Points,
) {
    pts.coords_mut().iter_mut().for_each(|v| *v += 0.0);
    let [order, fresh, tmp] = bufs;
    let (len, old) = (pts.len(), old.min(pts.len()));
    let first = |a: usize, b: usize| pts[a][0].total_cmp(&pts[b][0]);
    debug_assert!((1..old).all(|i| lex(&pts[i - 1], &pts[i]).is_lt()));
    order.clear();
    if old == 0 {
        order.extend(0..len);
        order.sort_by(|&a, &b| first(a, b));
    } else {
        // the stable sort: the old points are in order, and come first among equal keys
        tmp.clear();
        tmp.extend(old..len);
        tmp.sort_by(|&a, &b| first(a, b));
        let (mut i, mut j) = (0, 0);
        while i < old || j < tmp.len() {
            if i < old && (j == tmp.len() || first(tmp[j], i).is_ge()) {
                order.push(i);
                i += 1;
            } else {
                order.push(tmp[j]);
                j += 1;
            }
        }
    }
    let tol = VERTEX_MERGE_TOL * s;
    // Whether `p` is within the tolerance of a kept point among `ks` (in the order above, so
    // the ones whose first coordinates are close are the last ones).
    let dup = |ks: &[usize], p: &[f64]| {
        ks.iter()
            .rev()
            .take_while(|&&k| pts[k][0] >= p[0] - tol)
            .any(|&k| within(&pts[k], p, tol))
    };
    // `order` becomes the kept indices, in place: `kept` of them come first; `fresh`, the kept
    // ones from `old` on
    fresh.clear();
    let mut kept = 0;
    for j in 0..order.len() {
        let i = order[j];
        let p = &pts[i];
        let is_dup = if i < old {
            dup(fresh, p)
        } else {
            dup(&order[..kept], p)
        };
        if !is_dup {
            order[kept] = i;
            kept += 1;
            if i >= old {
                fresh.push(i);
            }
        }
    }
    order.truncate(kept);
    out.reset(pts.dim());
    if old == 0 {
        order.sort_by(|&a, &b| lex(&pts[a], &pts[b]));
        for &i in order.iter() {
            out.push(&pts[i]);
        }
        return;
    }
    // the kept old points in index order (which is their lexicographic order), merged with
    // the kept new ones sorted
    tmp.clear();
    tmp.extend(order.iter().filter(|&&i| i < old));
    tmp.sort_unstable();
    fresh.sort_by(|&a, &b| lex(&pts[a], &pts[b]));
    let (mut i, mut j) = (0, 0);
    while i < tmp.len() || j < fresh.len() {
        if i < tmp.len() && (j == fresh.len() || lex(&pts[tmp[i]], &pts[fresh[j]]).is_lt()) {
            out.push(&pts[tmp[i]]);
            i += 1;
        } else {
            out.push(&pts[fresh[j]]);
            j += 1;
        }
    }
}
