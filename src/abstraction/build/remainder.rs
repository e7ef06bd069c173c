//! The remainder `X \ ∪X_M`: what the construction knows about it from order to order
//! (whether it exists, a cover of it by convex pieces), and the transitions into it with their
//! input sets (a box around the exact ones, intersected with U).

use super::*;

/// What the construction knows about `X \ ∪X_M`.
#[derive(Debug, Clone)]
pub(super) struct Remainder<C> {
    /// Positive volume.
    pub(super) exists: bool,
    /// Convex pieces whose union contains it (an over-approximation, used for the transitions
    /// into the remainder).
    pub(super) cover: Vec<C>,
    /// The cover is unknown (X_0 leaves a gap): every cell may reach the remainder.
    pub(super) unknown: bool,
}

/// The remainder of X_{M+1}, exactly and without volumes. `∪X_{M+1} ⊆ ∪X_M`, so a remainder
/// never disappears. When X_M covers X, its union is all of X (a closed set covering X up to
/// a null set is X), so `∪X_{M+1}` is `∪_j Y_j ∩ Pre_i(X)` up to the lower-dimensional sets
/// Bisim drops, and a remainder appears iff some `Y_j \ Pre_i(X)` is full-dimensional. The
/// cover grows by those parts and by the parts of cells that can reach the old cover (every
/// point of the new remainder is in one of them, up to a null set).
pub(super) fn next_remainder<B: Backend>(
    b: &B,
    cur: &[Item<B::C>],
    rem: &Remainder<B::C>,
) -> GResult<Remainder<B::C>> {
    let mut outside = Vec::new();
    for it in cur {
        // `Y \ ∪_i Pre_i(X)` over the modes that can apply in Y (one without a discrete
        // input), as pieces: what no choice keeps in X.
        let mut pieces = vec![it.c.clone()];
        for (_, m) in it.choices() {
            let mut next = Vec::new();
            for p in &pieces {
                if !b.inside_pre_x(m, p)? {
                    next.extend(b.outside_pre_x(m, p)?);
                }
            }
            pieces = next;
            if pieces.is_empty() {
                break;
            }
        }
        outside.extend(pieces);
    }
    if !rem.exists && outside.is_empty() {
        return Ok(Remainder {
            exists: false,
            cover: Vec::new(),
            unknown: false,
        });
    }
    let mut cover = rem.cover.clone();
    cover.extend(outside);
    for it in cur {
        for p in &rem.cover {
            for (_, m) in it.choices() {
                if let Some(pre) = b.pre(m, p)? {
                    if let Some(q) = b.meet(&it.c, &pre)? {
                        cover.push(q);
                    }
                }
            }
        }
    }
    let mut seen = HashSet::new();
    cover.retain(|c| seen.insert(b.key(c)));
    Ok(Remainder {
        exists: true,
        cover,
        unknown: rem.unknown,
    })
}

/// Transitions into the remainder: `j → remainder` when `Y_j ∩ Pre_i(P)` is full-dimensional
/// for a piece P of the remainder's cover (from every cell, with input set U, when no cover is
/// known); the input set is the smallest box containing the input sets towards those pieces,
/// intersected with U (a superset of the exact input set: sound for the simulation relation).
pub(super) fn remainder_edges<B: Backend>(
    b: &B,
    sys: &System,
    cur: &[Item<B::C>],
    rem: &Remainder<B::C>,
    with_inputs: bool,
) -> GResult<Vec<RemEdges>> {
    let targets = &rem.cover;
    // Each remainder piece's pre-set, once per mode in use (not once per cell).
    let modes: std::collections::BTreeSet<usize> = cur
        .iter()
        .flat_map(|it| it.choices())
        .map(|(_, m)| m)
        .collect();
    let jobs: Vec<(usize, usize)> = modes
        .iter()
        .flat_map(|&m| (0..targets.len()).map(move |p| (m, p)))
        .collect();
    let found: Vec<Option<B::Pre>> = jobs
        .par_iter()
        .map(|&(m, p)| b.pre(m, &targets[p]))
        .collect::<GResult<_>>()?;
    let pres: std::collections::HashMap<(usize, usize), Option<B::Pre>> =
        jobs.into_iter().zip(found).collect();
    let pre_of = |m: usize, p: usize| pres.get(&(m, p)).and_then(Option::as_ref);
    let edge = |it: &Item<B::C>, mode: usize| -> GResult<Option<Option<Polytope>>> {
        let mut hit: Vec<Polytope> = Vec::new();
        let mut any = false;
        if rem.unknown {
            any = true;
            if with_inputs {
                hit.push(sys.u.clone());
            }
        }
        for (pi, p) in targets.iter().enumerate() {
            if let Some(pre) = pre_of(mode, pi) {
                if b.meets(&it.c, pre)? {
                    any = true;
                    if with_inputs {
                        hit.push(b.input_set(mode, &it.c, p)?);
                    }
                }
            }
        }
        if !any {
            return Ok(None);
        }
        if !with_inputs {
            return Ok(Some(None));
        }
        Ok(Some(Some(box_hull(&hit, &sys.u)?)))
    };
    cur.par_iter()
        .map(|it| {
            let mut out = Vec::new();
            for (choice, mode) in it.choices() {
                if let Some(inputs) = edge(it, mode)? {
                    out.push((choice, inputs));
                }
            }
            Ok(out)
        })
        .collect()
}

/// A cell's transitions into the remainder: per value of the discrete input that has one
/// (one at most without a discrete input), its input set (`None` below the emitted order).
pub(super) type RemEdges = Vec<(Option<usize>, Option<Polytope>)>;

/// The smallest box containing the polytopes, intersected with U (U itself when a polytope's
/// box cannot be computed).
pub(super) fn box_hull(ps: &[Polytope], u: &Polytope) -> GResult<Polytope> {
    if ps.len() == 1 {
        return Ok(ps[0].clone());
    }
    let m = u.dim();
    let mut lo = vec![f64::INFINITY; m];
    let mut hi = vec![f64::NEG_INFINITY; m];
    for p in ps {
        // In 1-D and 2-D the box comes from the vertices (no LP).
        let verts = if m <= 2 && m > 0 {
            super::super::vertices_of(p).ok()
        } else {
            None
        };
        match verts {
            Some(vs) if !vs.is_empty() => {
                for v in vs {
                    for i in 0..m {
                        lo[i] = lo[i].min(v[i]);
                        hi[i] = hi[i].max(v[i]);
                    }
                }
            }
            _ => match p.bounding_box() {
                Ok(bb) => {
                    for i in 0..m {
                        lo[i] = lo[i].min(bb.lo[i]);
                        hi[i] = hi[i].max(bb.hi[i]);
                    }
                }
                Err(_) => return Ok(u.clone()),
            },
        }
    }
    u.intersect(&Polytope::from_box(&lo, &hi)?)
}
