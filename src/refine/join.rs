//! Joining pieces back once the rounds stop (docs/semantics.md, "Joining pieces back"),
//! for every kind of spec: the reach games of co-safe specs (`rounds`) and the games of specs
//! beyond co-safe (`omega`).
//!
//! The rounds cut cells until the winning region appears, so the cover ends up about as fine
//! everywhere as it must be at the region's border. Once they stop, the pieces Split cut
//! from one cell are joined back into it, level by level, where that changes no outcome:
//!
//! - pieces that lose for every task and automaton state: the whole loses too (under any
//!   class its successors include a losing piece's, so the environment can play on as
//!   there), and no winning state's strategy ever stepped into them, so the winning region
//!   is the same set;
//! - pieces that win for the same automaton states, of the tasks whose wins may be joined
//!   ([`JoinGame::joins_wins`]: safety and reach games), when the whole, with its own exact
//!   transitions and classes, wins for them too. Only solving the game again decides it: a
//!   reach game's winning set is a least fixed point, so a whole's win can depend on cells
//!   that depend on it. A whole that does not win is cut again into the same pieces. For a
//!   safety game that restores the winning region (every cell inside the old winning set
//!   then has a class whose successors stay inside it, a post-fixed point of the safety
//!   operator); for a reach game the check below does. Büchi and co-Büchi wins are not
//!   joined (a whole can break the progress their strategies need).
//!
//! A level after which any task's coverage is lower is undone entirely: every whole of it is
//! cut again, which gives back the cover from before the level, and the joining stops. So
//! the coverage of every task is what the rounds reached, with fewer cells to store, to
//! replay and to export.

use super::RefineError;
use crate::abstraction::adaptive::{Adaptive, RefineStep};
use crate::abstraction::Backend;
use std::collections::{BTreeMap, HashMap, HashSet};

/// Relative slack of the check that a cell's pieces fill it (their volumes against its own):
/// a cut that left a piece out (a flat piece dropped) is never joined.
pub const PIECES_VOLUME_TOL: f64 = 1e-9;

/// How often a group is joined at most. A whole of a reach game that does not win is tried
/// once more when other wholes of its level did not win either: a whole that loses makes the cells that
/// won through its pieces lose, and wholes that needed those cells with them, which win once
/// it is cut again.
const MAX_TRIES: u8 = 2;

/// One cut of the rounds: the cell that was cut and its pieces.
struct Cut<C> {
    whole: C,
    /// The axis it was cut along, or `None` for the split policy (to cut it again the same
    /// way).
    axis: Option<usize>,
    /// The slot the whole had (or has again once joined).
    slot: usize,
    /// The slots of its pieces.
    pieces: Vec<usize>,
    /// Never joined: its pieces do not fill it, or its whole was cut again after a join
    /// and may not be tried again.
    frozen: bool,
    /// How often its whole was joined and cut again.
    tries: u8,
}

/// The cuts of the rounds, as a forest over the slots.
pub(super) struct Cuts<C> {
    cuts: Vec<Cut<C>>,
    /// A piece's slot → the cut that made it.
    owner: HashMap<usize, usize>,
}

/// The cells a round is about to cut: `(slot, its cell, its volume, the axis or `None` for
/// the split policy)`.
pub(super) type Wholes<C> = Vec<(usize, C, f64, Option<usize>)>;

impl<C: Clone> Cuts<C> {
    pub(super) fn new() -> Self {
        Cuts {
            cuts: Vec::new(),
            owner: HashMap::new(),
        }
    }

    /// What [`Cuts::record`] needs of the cells about to be cut, taken before the cut.
    pub(super) fn wholes<B: Backend<C = C>>(
        ad: &Adaptive<B>,
        picks: &[usize],
        axes: &BTreeMap<usize, usize>,
    ) -> Wholes<C> {
        picks
            .iter()
            .map(|&s| (s, ad.cell(s).clone(), ad.volume(s), axes.get(&s).copied()))
            .collect()
    }

    /// Records the cuts `step` made of `wholes`.
    pub(super) fn record<B: Backend<C = C>>(
        &mut self,
        ad: &Adaptive<B>,
        wholes: Wholes<C>,
        step: &RefineStep,
    ) {
        for (slot, whole, volume, axis) in wholes {
            let Some(pieces) = step.children.get(&slot) else {
                continue;
            };
            let filled: f64 = pieces.iter().map(|&p| ad.volume(p)).sum();
            let k = self.cuts.len();
            for &p in pieces {
                self.owner.insert(p, k);
            }
            self.cuts.push(Cut {
                whole,
                axis,
                slot,
                pieces: pieces.clone(),
                frozen: (filled - volume).abs() > PIECES_VOLUME_TOL * volume.max(f64::MIN_POSITIVE),
                tries: 0,
            });
        }
    }
}

/// Per live slot, its outcome: per task and automaton state, whether it wins.
pub(super) type Outcomes = HashMap<usize, Vec<bool>>;

/// The game a joining works on: the cover and its tasks' winning regions, brought up to date
/// after every change ([`JoinGame::solve`]).
pub(super) trait JoinGame<C> {
    /// Per live slot, its outcome as the last solve found it (the bits in a fixed order of
    /// tasks and automaton states).
    fn outcomes(&self) -> Outcomes;
    /// Per outcome bit, whether a win there may be joined (the module docs).
    fn joins_wins(&self) -> Vec<bool>;
    /// Per task, its coverage as the last solve found it.
    fn coverage(&self) -> Result<Vec<f64>, RefineError>;
    /// Live cells.
    fn cells(&self) -> usize;
    /// Is the slot live?
    fn is_live(&self, slot: usize) -> bool;
    /// Replaces each group of pieces by its whole ([`Adaptive::join`]); the whole's slot per
    /// group.
    fn join(&mut self, groups: Vec<(Vec<usize>, C)>) -> Result<Vec<Option<usize>>, RefineError>;
    /// Cuts the picked slots, each along its axis where `axes` gives one and otherwise by the
    /// split policy ([`Adaptive::refine_with`]).
    fn cut(
        &mut self,
        picked: &[usize],
        axes: &BTreeMap<usize, usize>,
    ) -> Result<RefineStep, RefineError>;
    /// Solves every task again on the current cover.
    fn solve(&mut self) -> Result<(), RefineError>;
    /// Gives the wholes that do not win as their pieces did (live slots) another way to win
    /// than being cut again, where the game has one (finer input classes, as the rounds
    /// give a picked cell); the wholes that may win now, for the next solve to decide.
    fn rescue(&mut self, wholes: &[usize]) -> Result<Vec<usize>, RefineError>;
    /// Does a whole's win hang on its neighbours (a reach game)? Then a level joins only
    /// groups that are not neighbours, so that every whole is judged among cells that won
    /// already; otherwise every joinable group at once.
    fn independent_levels(&self) -> bool;
    /// The live cells a live cell has transitions from or to.
    fn neighbours(&self, slot: usize) -> Vec<usize>;
    /// Can the whole of the live `pieces` keep their outcome `want`? A cheap necessary
    /// condition from what the game knows of the pieces (`true` where it cannot tell): a
    /// group that fails it is tried only once every group that passes has been.
    fn may_keep(&self, _pieces: &[usize], _want: &[bool]) -> bool {
        true
    }
    /// About how many seconds joining the live `pieces` into their whole costs (its
    /// transitions and classes, and its neighbours' towards it), at the rate the rounds
    /// measured; 0 before a round measured one.
    fn join_secs(&self, pieces: &[usize]) -> f64;
}

/// The transitions of the live `pieces`, both ways: what joining them into their whole
/// computes again, for [`JoinGame::join_secs`].
pub(super) fn pieces_transitions<B: Backend>(ad: &Adaptive<B>, pieces: &[usize]) -> usize {
    pieces
        .iter()
        .map(|&p| {
            let (out, inc) = ad.degree(p);
            out + inc
        })
        .sum()
}

/// The groups of one level: all of them, or, where the game asks for it
/// ([`JoinGame::independent_levels`]), the first ones in order whose pieces are no
/// neighbours of the pieces of a group taken before (the others wait for a later level).
fn level_of<C, G: JoinGame<C>>(
    game: &G,
    cuts: &Cuts<C>,
    groups: Vec<(usize, Vec<bool>)>,
) -> Vec<(usize, Vec<bool>)> {
    if !game.independent_levels() {
        return groups;
    }
    let mut blocked: HashSet<usize> = HashSet::new();
    let mut out = Vec::new();
    for (k, want) in groups {
        let pieces = &cuts.cuts[k].pieces;
        if pieces.iter().any(|p| blocked.contains(p)) {
            continue;
        }
        for &p in pieces {
            blocked.insert(p);
            blocked.extend(game.neighbours(p));
        }
        out.push((k, want));
    }
    out
}

/// The joined wholes (slot → its cut) whose outcome differs from their pieces'.
fn failed(
    groups: &[(usize, Vec<bool>)],
    slots: &[Option<usize>],
    now: &Outcomes,
) -> BTreeMap<usize, usize> {
    let mut out = BTreeMap::new();
    for (&(k, ref want), j) in groups.iter().zip(slots) {
        if let Some(j) = *j {
            if now.get(&j) != Some(want) {
                out.insert(j, k);
            }
        }
    }
    out
}

/// The cuts whose pieces are all live with one outcome that joining keeps (see the module
/// docs), with that outcome; the ones tried before last.
fn joinable<C>(cuts: &Cuts<C>, now: &Outcomes, wins: &[bool]) -> Vec<(usize, Vec<bool>)> {
    let mut out = Vec::new();
    for (k, cut) in cuts.cuts.iter().enumerate() {
        if cut.frozen || cut.pieces.is_empty() {
            continue;
        }
        let Some(first) = now.get(&cut.pieces[0]) else {
            continue;
        };
        let same = cut.pieces.iter().all(|p| now.get(p) == Some(first));
        let keeps = first.iter().zip(wins).all(|(&w, &ok)| !w || ok);
        if same && keeps {
            out.push((k, first.clone()));
        }
    }
    out.sort_by_key(|&(k, _)| cuts.cuts[k].tries);
    out
}

/// What a joining did to the cover.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(super) struct Joined {
    /// Cells removed (before minus after).
    pub(super) removed: usize,
    /// Any cell was joined, even if cut again: the cover has new slots (its cells can be the
    /// same as before), so anything built on the slots of before is stale.
    pub(super) changed: bool,
}

/// Joins pieces back, level by level, while `time_left` allows another level as long as the
/// last one (see the module docs); the game is solved on the cover it leaves.
pub(super) fn join_back<C: Clone, G: JoinGame<C>>(
    game: &mut G,
    cuts: &mut Cuts<C>,
    time_left: &dyn Fn(f64) -> bool,
) -> Result<Joined, RefineError> {
    let before = game.cells();
    let wins = game.joins_wins();
    let mut changed = false;
    // The seconds of the last level: the next one is not started unless it fits as well.
    let mut last_level = 0.0;
    while time_left(last_level) {
        let t_level = std::time::Instant::now();
        let now = game.outcomes();
        // The groups whose wholes may keep their outcome first: one that cannot is cut
        // again after its level, which costs its exact transitions and classes twice.
        let (likely, unlikely): (Vec<_>, Vec<_>) = joinable(cuts, &now, &wins)
            .into_iter()
            .partition(|(k, want)| game.may_keep(&cuts.cuts[*k].pieces, want));
        let unlikely_level = likely.is_empty();
        let mut groups = level_of(game, cuts, if unlikely_level { unlikely } else { likely });
        // Only the groups whose joining fits in the time left, at the rounds' rate: a run
        // whose rounds spent the budget joined 1,741 groups in one first level 5.3 s past it
        // (mpt_pwa3d_w, 60 s), when nothing but the last level's seconds bounded a level.
        let mut spent = 0.0;
        let fit = groups
            .iter()
            .take_while(|(k, _)| {
                spent += game.join_secs(&cuts.cuts[*k].pieces);
                time_left(spent)
            })
            .count();
        groups.truncate(fit);
        if groups.is_empty() {
            break;
        }
        let coverage = game.coverage()?;
        let asked: Vec<(Vec<usize>, C)> = groups
            .iter()
            .map(|&(k, _)| (cuts.cuts[k].pieces.clone(), cuts.cuts[k].whole.clone()))
            .collect();
        let slots = game.join(asked)?;
        for (&(k, _), j) in groups.iter().zip(&slots) {
            let Some(j) = *j else { continue };
            cuts.rejoined(k, j);
            changed = true;
        }
        game.solve()?;
        // A whole whose outcome differs from its pieces' is rescued, or else cut again the
        // same way.
        let mut again = failed(&groups, &slots, &game.outcomes());
        let rescued = game.rescue(&again.keys().copied().collect::<Vec<_>>())?;
        if !rescued.is_empty() {
            game.solve()?;
            again = failed(&groups, &slots, &game.outcomes());
        }
        if !again.is_empty() {
            // Alone in failing, a whole fails on its own; with others, it may be their doing
            // (measured on reach games, whose levels are cheap to solve again; a level of a
            // game beyond co-safe is a full solve of every task).
            let retry = again.len() > 1 && !unlikely_level && game.independent_levels();
            cut_wholes_again(game, cuts, &again, retry)?;
            game.solve()?;
        }
        if std::env::var_os(super::TRACE_VAR).is_some() {
            eprintln!(
                "trace: join level{}: {} groups joined, {} rescued by finer inputs, {} cut again, {} cells, {:.3} s",
                if unlikely_level { " (groups judged unlikely)" } else { "" },
                groups.len(),
                rescued.len(),
                again.len(),
                game.cells(),
                t_level.elapsed().as_secs_f64()
            );
        }
        // Should a coverage drop (a reach game's whole cut again can leave a cell that won
        // through it losing), every whole of this level is cut again, which gives back the
        // cover (the same cells) and so the outcomes from before the level, and the joining
        // stops.
        let dropped = game
            .coverage()?
            .iter()
            .zip(&coverage)
            .any(|(&now, &was)| now < was - super::GAIN_TOL);
        if dropped {
            let level: BTreeMap<usize, usize> = groups
                .iter()
                .zip(&slots)
                .filter_map(|(&(k, _), j)| j.filter(|&j| game.is_live(j)).map(|j| (j, k)))
                .collect();
            cut_wholes_again(game, cuts, &level, false)?;
            game.solve()?;
            break;
        }
        last_level = t_level.elapsed().as_secs_f64();
    }
    Ok(Joined {
        removed: before.saturating_sub(game.cells()),
        changed,
    })
}

/// Cuts the joined wholes of `which` (joined slot → its cut) again, each along its cut's
/// axis, which gives back the pieces they were joined from; with `retry`, a cut may be
/// joined again later, up to [`MAX_TRIES`] times.
fn cut_wholes_again<C, G: JoinGame<C>>(
    game: &mut G,
    cuts: &mut Cuts<C>,
    which: &BTreeMap<usize, usize>,
    retry: bool,
) -> Result<(), RefineError> {
    let picked: Vec<usize> = which.keys().copied().collect();
    let axes = which
        .iter()
        .filter_map(|(&j, &k)| Some((j, cuts.cuts[k].axis?)))
        .collect();
    let step = game.cut(&picked, &axes)?;
    for (&j, &k) in which {
        cuts.cut_again(k, step.children.get(&j), retry);
    }
    Ok(())
}

impl<C> Cuts<C> {
    /// Cut `k`'s pieces are now one cell again, in slot `j`.
    fn rejoined(&mut self, k: usize, j: usize) {
        let old = self.cuts[k].slot;
        for p in std::mem::take(&mut self.cuts[k].pieces) {
            self.owner.remove(&p);
        }
        self.cuts[k].slot = j;
        if let Some(up) = self.owner.remove(&old) {
            for p in self.cuts[up].pieces.iter_mut() {
                if *p == old {
                    *p = j;
                }
            }
            self.owner.insert(j, up);
        }
    }

    /// Cut `k`'s whole, once joined, was cut again into `pieces`; it stays cut unless
    /// `retry` and it has tries left. The cut above keeps the joined slot among its pieces:
    /// no longer live, so not joinable unless cut `k` is joined again (in a new slot,
    /// [`Cuts::rejoined`]).
    fn cut_again(&mut self, k: usize, pieces: Option<&Vec<usize>>, retry: bool) {
        let cut = &mut self.cuts[k];
        cut.tries = cut.tries.saturating_add(1);
        cut.frozen = !retry || cut.tries >= MAX_TRIES;
        cut.pieces = pieces.cloned().unwrap_or_default();
        for &p in &cut.pieces {
            self.owner.insert(p, k);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    /// A cover whose cells all lose, so that every group may be joined and no whole is cut
    /// again; it records how many groups each level joined.
    struct Losing {
        live: BTreeSet<usize>,
        next: usize,
        secs_per_group: f64,
        levels: Vec<usize>,
    }

    impl JoinGame<()> for Losing {
        fn outcomes(&self) -> Outcomes {
            self.live.iter().map(|&s| (s, vec![false])).collect()
        }
        fn joins_wins(&self) -> Vec<bool> {
            vec![true]
        }
        fn coverage(&self) -> Result<Vec<f64>, RefineError> {
            Ok(vec![0.0])
        }
        fn cells(&self) -> usize {
            self.live.len()
        }
        fn is_live(&self, slot: usize) -> bool {
            self.live.contains(&slot)
        }
        fn join(
            &mut self,
            groups: Vec<(Vec<usize>, ())>,
        ) -> Result<Vec<Option<usize>>, RefineError> {
            self.levels.push(groups.len());
            Ok(groups
                .into_iter()
                .map(|(pieces, ())| {
                    for p in pieces {
                        self.live.remove(&p);
                    }
                    self.next += 1;
                    self.live.insert(self.next);
                    Some(self.next)
                })
                .collect())
        }
        fn cut(
            &mut self,
            _picked: &[usize],
            _axes: &BTreeMap<usize, usize>,
        ) -> Result<RefineStep, RefineError> {
            Ok(RefineStep::default())
        }
        fn solve(&mut self) -> Result<(), RefineError> {
            Ok(())
        }
        fn rescue(&mut self, _wholes: &[usize]) -> Result<Vec<usize>, RefineError> {
            Ok(Vec::new())
        }
        fn independent_levels(&self) -> bool {
            false
        }
        fn neighbours(&self, _slot: usize) -> Vec<usize> {
            Vec::new()
        }
        fn join_secs(&self, _pieces: &[usize]) -> f64 {
            self.secs_per_group
        }
    }

    /// `groups` cuts of one cell each into two pieces (slots 0, 1; 2, 3; …), and the game.
    fn cover(groups: usize, secs_per_group: f64) -> (Losing, Cuts<()>) {
        let mut cuts = Cuts::new();
        for k in 0..groups {
            let pieces = vec![2 * k, 2 * k + 1];
            for &p in &pieces {
                cuts.owner.insert(p, k);
            }
            cuts.cuts.push(Cut {
                whole: (),
                axis: None,
                slot: 1000 + k,
                pieces,
                frozen: false,
                tries: 0,
            });
        }
        let game = Losing {
            live: (0..2 * groups).collect(),
            next: 2000,
            secs_per_group,
            levels: Vec::new(),
        };
        (game, cuts)
    }

    #[test]
    fn a_level_takes_only_the_groups_that_fit_in_the_time_left() {
        // One second left, 0.3 s a group: three groups a level (0.9 s), the seventh alone.
        let (mut game, mut cuts) = cover(7, 0.3);
        let joined = join_back(&mut game, &mut cuts, &|next| next < 1.0).unwrap();
        assert_eq!(game.levels, vec![3, 3, 1]);
        assert_eq!(joined.removed, 7);
        assert_eq!(game.cells(), 7);
    }

    #[test]
    fn no_level_starts_when_one_group_does_not_fit() {
        let (mut game, mut cuts) = cover(5, 2.0);
        let joined = join_back(&mut game, &mut cuts, &|next| next < 1.0).unwrap();
        assert!(game.levels.is_empty());
        assert_eq!(
            joined,
            Joined {
                removed: 0,
                changed: false
            }
        );
        assert_eq!(game.cells(), 10);
    }
}
