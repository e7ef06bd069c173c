//! The clip of a [`VPoly`] by half-spaces, one double-description step per row that cuts it
//! (see the module docs of `vrep`), with the enumeration of every subset of rows as the
//! fallback when a step loses vertices; and the scratch buffers the steps reuse.

use super::*;

/// The buffers of [`VPoly::clip_one`] and of the result it finishes.
#[derive(Default)]
pub(super) struct Scratch {
    sl: Vec<f64>,
    cand: Points,
    all: Option<Rows>,
    bits: Vec<u64>,
    inside: Vec<usize>,
    outside: Vec<usize>,
    common: Vec<u64>,
    idx: Vec<usize>,
    flat: Vec<f64>,
    mat: Vec<f64>,
    rhs: Vec<f64>,
    pub(super) finish: FinishScratch,
}

thread_local! {
    /// The scratch buffers of this thread, taken by one operation at a time ([`with_scratch`]).
    static SCRATCH: Cell<Scratch> = Cell::new(Scratch::default());
}

/// Runs `f` with this thread's scratch buffers. They are taken out of [`SCRATCH`] for the
/// call and put back after it, so a nested call (none today) would get empty ones rather than
/// share them.
pub(super) fn with_scratch<R>(f: impl FnOnce(&mut Scratch) -> R) -> R {
    let mut sc = SCRATCH.with(Cell::take);
    let out = f(&mut sc);
    SCRATCH.with(|c| c.set(sc));
    out
}

impl VPoly {
    /// `self ∩ {rows}` (rows in any scaling), `None` when not full-dimensional. Rows that no
    /// vertex violates are skipped without work; the others clip one at a time.
    pub fn clip(&self, rows: &[HalfSpace]) -> Result<Option<VPoly>> {
        let mut raw = Rows::with_capacity(self.dim(), rows.len());
        for h in rows {
            super::super::rows::same_dim(self.dim(), h.a.len())?;
            raw.push(&h.a, h.b);
        }
        let Ok(unit) = unit_rows(&raw, self.scale) else {
            return Ok(None);
        };
        let out = with_scratch(|sc| {
            let mut cur = std::borrow::Cow::Borrowed(self);
            for i in 0..unit.m() {
                match cur.clip_one(unit.row(i), unit.b[i], sc)? {
                    Clip::Unchanged => {}
                    Clip::Empty => return Ok(Some(None)),
                    Clip::New(p) => cur = std::borrow::Cow::Owned(p),
                    Clip::Lost => return Ok(None),
                }
            }
            Ok(Some(Some(cur.into_owned())))
        });
        let out = match out {
            Ok(Some(Some(p))) if self.dim() >= 3 && !p.vertices_are_vertices() => {
                self.clip_by_enumeration(&unit)
            }
            Ok(Some(done)) => Ok(done),
            Ok(None) => self.clip_by_enumeration(&unit),
            Err(e) => Err(e),
        };
        flush_steps();
        out
    }

    /// `self ∩ {rows}` (unit rows) from `self`'s facets and the rows that cut it, by
    /// [`VPoly::from_bounded_rows`]'s enumeration of every `n`-subset: slower than the chain of
    /// double-description steps, and independent of the tight sets of its intermediate
    /// results, so [`VPoly::clip`] redoes a chain this way when a step was lost (`Clip::Lost`)
    /// or its result has a vertex that its facets do not pin down.
    pub(super) fn clip_by_enumeration(&self, unit: &Rows) -> Result<Option<VPoly>> {
        let feas = VERTEX_FEAS_TOL * self.scale;
        let mut all = self.rows.clone();
        for i in 0..unit.m() {
            let (a, b) = (unit.row(i), unit.b[i]);
            // a row that no vertex violates holds on all of `self`
            if self.verts.iter().any(|v| dot(a, v) - b > feas) {
                all.push(a, b);
            }
        }
        VPoly::enumerate_rows(&all, self.scale)
    }

    /// Does every vertex have `n` independent facets tight at it? A vertex that does not is
    /// not pinned down by the facets: facets were lost on the way (see `Clip::Lost`).
    pub(super) fn vertices_are_vertices(&self) -> bool {
        let n = self.dim();
        let tol = VERTEX_TIGHT_TOL * self.scale;
        let mut flat = Vec::new();
        self.verts.iter().all(|v| {
            flat.clear();
            let mut k = 0;
            for i in 0..self.rows.m() {
                if self.rows.slack(i, v).abs() <= tol {
                    flat.extend_from_slice(self.rows.row(i));
                    k += 1;
                }
            }
            k >= n && rank_in_place(k, n, &mut flat, AFFINE_RANK_TOL) == n
        })
    }

    /// One clip by a unit-normal row: a double-description step. The vertices of
    /// `P ∩ {a·x <= b}` are the vertices of `P` that satisfy the row and the points where the
    /// hyperplane crosses an edge of `P` from a kept vertex `p` to a cut-off one `q`; `p` and `q`
    /// span an edge iff the facets tight at both have rank `n - 1`. Why not every
    /// `(n-1)`-subset of facets: that costs `C(m, n-1)` solves per clip (the lifted set of an input
    /// set of the 2-D example has ten facets: 120 solves, against the dozen edges that cross), and
    /// it was most of the engine's time.
    pub(super) fn clip_one(&self, a: &[f64], b: f64, sc: &mut Scratch) -> Result<Clip> {
        let n = self.dim();
        let s = self.scale;
        let feas = VERTEX_FEAS_TOL * s;
        let tight = VERTEX_TIGHT_TOL * s;
        let Scratch {
            sl,
            cand,
            all,
            bits,
            inside,
            outside,
            common,
            idx,
            flat,
            mat,
            rhs,
            finish,
        } = sc;
        sl.clear();
        sl.extend(self.verts.iter().map(|v| dot(a, v) - b));
        if sl.iter().all(|&x| x <= feas) {
            return Ok(Clip::Unchanged);
        }
        if sl.iter().all(|&x| x >= -tight) {
            // at most a face of `self` remains
            return Ok(Clip::Empty);
        }
        let m = self.rows.m();
        cand.reset(n);
        for (v, _) in self.verts.iter().zip(sl.iter()).filter(|(_, &x)| x <= feas) {
            cand.push(v);
        }
        // the kept vertices are apart as this clip's deduplication counts it
        let old = if self.apart >= VERTEX_MERGE_TOL * s {
            cand.len()
        } else {
            0
        };
        let all = all.get_or_insert_with(|| Rows::new(n));
        all.n = n;
        all.a.clear();
        all.b.clear();
        all.a.extend_from_slice(&self.rows.a);
        all.b.extend_from_slice(&self.rows.b);
        all.push(a, b);
        // The facets tight at each vertex, as bit sets (known after a clip).
        let words = m.div_ceil(64).max(1);
        let bits = self.tight_bits(words, tight, bits);
        // Kept vertices strictly inside, cut-off ones strictly outside: a vertex within the
        // feasibility tolerance of the hyperplane is kept and is itself the crossing point.
        inside.clear();
        inside.extend((0..sl.len()).filter(|&k| sl[k] < -feas));
        outside.clear();
        outside.extend((0..sl.len()).filter(|&k| sl[k] > feas));
        if inside.len() * outside.len() > MAX_VREP_SUBSETS {
            return Err(too_complex("polytope clip", n));
        }
        common.clear();
        common.resize(words, 0);
        mat.clear();
        mat.resize(n * n, 0.0);
        rhs.clear();
        rhs.resize(n, 0.0);
        for &p in inside.iter() {
            for &q in outside.iter() {
                let tight_at = |k: usize| &bits[k * words..(k + 1) * words];
                if !self.edge_facets(tight_at(p), tight_at(q), common, idx, flat) {
                    continue;
                }
                // The crossing point solves the edge's facets and the new row, as the first
                // `n - 1` of them (in index order) that are independent with the row, with
                // every pivot at least CROSSING_PIVOT_TOL, give it. Where no subset is that
                // well conditioned, or its solution is not feasible (an ill-conditioned solve
                // lands off the edge), the crossing is interpolated along the edge instead:
                // a point of the segment from a kept vertex to a cut one, on the row's
                // hyperplane, is in the clipped set. Dropping it instead lost a vertex, and
                // with it the volume around it (issue 21: a 4-D pre-set clip came out empty).
                let found = self.crossing(a, b, idx, mat, rhs);
                if found && (0..all.m()).all(|k| all.slack(k, rhs) <= feas) {
                    cand.push(rhs);
                } else {
                    let t = sl[p] / (sl[p] - sl[q]);
                    let (v, w) = (&self.verts[p], &self.verts[q]);
                    cand.push_iter(v.iter().zip(w).map(|(x, y)| x + t * (y - x)));
                }
            }
        }
        Ok(match VPoly::finish_clip(all, cand, old, s, true, finish)? {
            Some(p) => Clip::New(p),
            // A vertex strictly inside the row keeps a full-dimensional piece of `self` around
            // it, so an empty result means the double-description step lost vertices (see
            // `Clip::Lost`).
            None if sl.iter().any(|&x| x < -tight) => Clip::Lost,
            None => Clip::Empty,
        })
    }

    /// The facets tight at each vertex, as bit sets of `words` words per vertex: `self.tight`
    /// when known (after a clip), else computed into `bits` at the tolerance `tight`.
    fn tight_bits<'a>(&'a self, words: usize, tight: f64, bits: &'a mut Vec<u64>) -> &'a [u64] {
        if !self.tight.is_empty() {
            return &self.tight;
        }
        let m = self.rows.m();
        bits.clear();
        bits.resize(self.verts.len() * words, 0);
        for (k, v) in self.verts.iter().enumerate() {
            for i in 0..m {
                if (self.rows.b[i] - dot(self.rows.row(i), v)).abs() <= tight {
                    bits[k * words + i / 64] |= 1 << (i % 64);
                }
            }
        }
        bits
    }

    /// Do two vertices, with the tight facets `at_p` and `at_q` (bit sets), span an edge: do
    /// the facets tight at both have rank `n - 1`? Leaves those facets' indices in `idx`
    /// (`common` and `flat` are buffers).
    fn edge_facets(
        &self,
        at_p: &[u64],
        at_q: &[u64],
        common: &mut [u64],
        idx: &mut Vec<usize>,
        flat: &mut Vec<f64>,
    ) -> bool {
        let (n, m) = (self.dim(), self.rows.m());
        let mut count = 0u32;
        for w in 0..common.len() {
            common[w] = at_p[w] & at_q[w];
            count += common[w].count_ones();
        }
        if (count as usize) + 1 < n {
            return false;
        }
        idx.clear();
        idx.extend((0..m).filter(|&i| common[i / 64] >> (i % 64) & 1 == 1));
        flat.clear();
        for &i in idx.iter() {
            flat.extend_from_slice(self.rows.row(i));
        }
        rank_in_place(idx.len(), n, flat, AFFINE_RANK_TOL) + 1 == n
    }

    /// The point where the row `a · x = b` crosses the edge whose facets are `idx`, into
    /// `rhs`: the solution of the first `n - 1` of the facets (in index order) that, with the
    /// row, give a solve with every pivot at least [`CROSSING_PIVOT_TOL`] and a finite
    /// solution. `false` when no subset does (`mat` is a buffer of `n × n`).
    fn crossing(&self, a: &[f64], b: f64, idx: &[usize], mat: &mut [f64], rhs: &mut [f64]) -> bool {
        let n = self.dim();
        let mut found = false;
        for_each_subset(idx.len(), n - 1, |sub| {
            for (r, &k) in sub.iter().enumerate() {
                let i = idx[k];
                mat[r * n..(r + 1) * n].copy_from_slice(self.rows.row(i));
                rhs[r] = self.rows.b[i];
            }
            mat[(n - 1) * n..].copy_from_slice(a);
            rhs[n - 1] = b;
            found = solve_pivot(n, mat, rhs).is_some_and(|p| p >= CROSSING_PIVOT_TOL)
                && rhs.iter().all(|v| v.is_finite());
            !found
        });
        found
    }
}

/// The outcome of one clip.
pub(super) enum Clip {
    Unchanged,
    Empty,
    New(VPoly),
    /// The step found no full-dimensional result although a vertex lies strictly inside the
    /// row, which keeps a full-dimensional piece of the polytope around it: near a degenerate
    /// vertex, crossing points closer together than the tight tolerance make the tight sets
    /// disagree and hide edges, so vertices (and facets) were lost. Issue 21: a 4-D pre-set
    /// clip came out empty this way, and five transitions were missing.
    Lost,
}
