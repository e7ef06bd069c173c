//! The axis a picked cell of a reach game is cut along (docs/refinement.md, "Where a cell is
//! cut").
//!
//! Halving the longest side makes near-cubes, while a controller often needs slabs: a cell
//! wins only when its image under some input class lies in winning cells of lower rank, so a
//! cell must be thinner than the step along the direction of motion, and may be wide across
//! it. So each picked cell is judged by its best class before and after each candidate cut
//! (the two halves along every axis), by boxes: the image box of a piece under a class
//! (interval arithmetic on `A`, `B`, `E`, exact for a box and otherwise the box of the
//! image) and the share of it that lies in winning successors of the class, inside X. The
//! cut kept is the one whose better half gains the most share over the whole cell; when no
//! cut gains more than [`CUT_GAIN_TOL`], the longest side is halved, as before.
//!
//! This only chooses where to cut: every piece still gets its exact transitions and classes,
//! so the abstraction and the controller stay exact whatever the choice.

use super::slot_game::SlotGame;
use super::{select, SlotClasses, REMAINDER_SLOT};
use crate::abstraction::adaptive::Adaptive;
use crate::abstraction::Backend;
use crate::model::System;
use std::collections::HashMap;

/// A cut is preferred to halving the longest side only when it gains more than this share
/// of a piece's image box (the shares are ratios of volumes, in `[0, 1]`).
pub const CUT_GAIN_TOL: f64 = 1e-9;

/// At most this many classes of a cell are judged (the first ones, in the grid's order): a
/// refined input grid can have thousands, and the choice of a cut needs only a sample.
pub const MAX_CUT_CLASSES: usize = 1024;

/// A box `(lo, hi)`.
type Bx = (Vec<f64>, Vec<f64>);

/// For each pick (a live slot) of a game task with cached classes, the axis to cut it along
/// (see the module docs); `None` where halving the longest side is as good.
pub(super) fn cut_axes<B: Backend>(
    sys: &System,
    ad: &Adaptive<B>,
    games: &[(&SlotGame, &HashMap<usize, SlotClasses>)],
    picks: &[usize],
) -> Vec<Option<usize>> {
    let Some(view) = View::new(sys, ad) else {
        return vec![None; picks.len()];
    };
    picks
        .iter()
        .map(|&s| {
            games
                .iter()
                .find_map(|(g, by_slot)| view.axis(g, by_slot.get(&s)?, s))
        })
        .collect()
}

/// What the cut choice reads of the system and the cover.
struct View<'v, B: Backend> {
    sys: &'v System,
    ad: &'v Adaptive<'v, B>,
    /// W's box (`None` without a disturbance).
    w: Option<Bx>,
}

impl<'v, B: Backend> View<'v, B> {
    fn new(sys: &'v System, ad: &'v Adaptive<'v, B>) -> Option<View<'v, B>> {
        let w = match &sys.disturbance {
            None => None,
            Some(d) => Some(d.w.axis_box().or_else(|| {
                let b = d.w.bounding_box().ok()?;
                Some((
                    b.lo.iter().copied().collect(),
                    b.hi.iter().copied().collect(),
                ))
            })?),
        };
        Some(View { sys, ad, w })
    }

    /// The axis to cut slot `s` along for this game, or `None` (see the module docs).
    fn axis(&self, g: &SlotGame, classes: &SlotClasses, s: usize) -> Option<usize> {
        let qs = select::relevant_losing(g, s);
        let mode = self.ad.mode(s);
        let (lo, hi) = self.ad.bbox(s);
        let n = lo.len();
        let inputs: Vec<(Bx, &[usize])> = classes
            .iter()
            .filter(|c| !c.leaves && !c.successors.is_empty())
            .take(MAX_CUT_CLASSES)
            .filter_map(|c| Some((input_box(c)?, c.successors.as_slice())))
            .collect();
        if inputs.is_empty() || qs.is_empty() {
            return None;
        }
        // The best share of a box under any class at any relevant losing DFA state.
        let best = |plo: &[f64], phi: &[f64]| -> f64 {
            let mut best = 0.0f64;
            for &q in &qs {
                for (u, succ) in &inputs {
                    best = best.max(self.share(g, q, mode, plo, phi, u, succ));
                }
            }
            best
        };
        let whole = best(lo, hi);
        let longest = (0..n).max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))?;
        let mut pick: Option<(f64, usize)> = None;
        for a in 0..n {
            let mid = 0.5 * (lo[a] + hi[a]);
            let (mut l_hi, mut h_lo) = (hi.to_vec(), lo.to_vec());
            l_hi[a] = mid;
            h_lo[a] = mid;
            let gain = best(lo, &l_hi).max(best(&h_lo, hi)) - whole;
            // Strictly better only: the lowest axis wins ties (deterministic).
            if pick.is_none_or(|(g, _)| gain > g + CUT_GAIN_TOL) {
                pick = Some((gain, a));
            }
        }
        let (gain, a) = pick?;
        (gain > CUT_GAIN_TOL && a != longest).then_some(a)
    }

    /// The share of the image box of the box `[plo, phi]` under the class with input box
    /// `u` and successors `succ` (slots) that lies in X and in successors winning after DFA
    /// state `q`.
    #[allow(clippy::too_many_arguments)]
    fn share(
        &self,
        g: &SlotGame,
        q: usize,
        mode: usize,
        plo: &[f64],
        phi: &[f64],
        u: &Bx,
        succ: &[usize],
    ) -> f64 {
        let (ilo, ihi) = self.image(mode, plo, phi, u);
        let total = volume(&ilo, &ihi);
        if total <= 0.0 {
            return 0.0;
        }
        let mut won = 0.0;
        for &k in succ {
            if k == REMAINDER_SLOT || !g.wins(k, g.step(k, q)) {
                continue;
            }
            let (klo, khi) = self.ad.bbox(k);
            won += overlap(&ilo, &ihi, klo, khi);
        }
        // Cells of the cover do not overlap and all lie in X, so what leaves X counts
        // against the share, as a class that leaves X loses.
        (won / total).clamp(0.0, 1.0)
    }

    /// The box of `A [plo, phi] + B u + E W + f` by interval arithmetic.
    fn image(&self, mode: usize, plo: &[f64], phi: &[f64], u: &Bx) -> Bx {
        let map = &self.sys.modes[mode].map;
        let e = self.sys.e(mode);
        let n = plo.len();
        let mut lo = vec![0.0; n];
        let mut hi = vec![0.0; n];
        for r in 0..n {
            let (mut c, mut rad) = (map.f[r], 0.0);
            let mut add = |coef: f64, l: f64, h: f64| {
                c += coef * 0.5 * (l + h);
                rad += coef.abs() * 0.5 * (h - l);
            };
            for k in 0..n {
                add(map.a[(r, k)], plo[k], phi[k]);
            }
            for j in 0..map.b.ncols().min(u.0.len()) {
                add(map.b[(r, j)], u.0[j], u.1[j]);
            }
            if let (Some(e), Some((wlo, whi))) = (e, &self.w) {
                for j in 0..e.ncols().min(wlo.len()) {
                    add(e[(r, j)], wlo[j], whi[j]);
                }
            }
            lo[r] = c - rad;
            hi[r] = c + rad;
        }
        (lo, hi)
    }
}

/// The box of a class's inputs when each of its polytopes is a box (a grid class), else
/// `None`. A class of a system with no inputs has the empty box.
fn input_box(c: &crate::synthesis::InputClass) -> Option<Bx> {
    let mut out: Option<Bx> = None;
    for p in &c.inputs {
        if p.dim() == 0 {
            return Some((Vec::new(), Vec::new()));
        }
        let (lo, hi) = p.axis_box()?;
        out = Some(match out {
            None => (lo, hi),
            Some((l, h)) => (
                l.iter().zip(&lo).map(|(a, b)| a.min(*b)).collect(),
                h.iter().zip(&hi).map(|(a, b)| a.max(*b)).collect(),
            ),
        });
    }
    out
}

fn volume(lo: &[f64], hi: &[f64]) -> f64 {
    lo.iter().zip(hi).map(|(l, h)| (h - l).max(0.0)).product()
}

fn overlap(alo: &[f64], ahi: &[f64], blo: &[f64], bhi: &[f64]) -> f64 {
    (0..alo.len())
        .map(|i| (ahi[i].min(bhi[i]) - alo[i].max(blo[i])).max(0.0))
        .product()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlap_and_volume_of_boxes() {
        assert_eq!(volume(&[0.0, 0.0], &[2.0, 3.0]), 6.0);
        assert_eq!(
            overlap(&[0.0, 0.0], &[2.0, 3.0], &[1.0, -1.0], &[5.0, 1.0]),
            1.0
        );
        assert_eq!(overlap(&[0.0], &[1.0], &[2.0], &[3.0]), 0.0);
    }
}
