//! Where a refinement's wall-clock seconds go, per phase (`pwac compile --timings` prints
//! them with the writing's; docs/refinement.md, "Timings").
//!
//! Two phases are clocked where their work is done: the abstraction by the cover itself
//! ([`crate::abstraction::adaptive::Adaptive::build_seconds`]: X_0, every cut and every join
//! with their exact transitions) and the input classes around each computation of them. The
//! game is the rest of the run (the games, the measures, the choice of cells), so that the
//! three add up to the whole.

/// Wall-clock seconds of one refinement, per phase; they add up to the run's.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseSeconds {
    /// Building the cover: X_0, the cuts and the joins, with their exact transitions.
    pub abstraction: f64,
    /// The input classes of the touched cells (and their finer grids).
    pub classes: f64,
    /// The rest: the games, the measures of progress and the choice of the cells to cut.
    pub game: f64,
}

impl PhaseSeconds {
    /// The phases of a run of `total` seconds, of which `abstraction` and `classes` were
    /// clocked; the game is the rest (never below 0, should the clocks overlap by rounding).
    pub fn of(total: f64, abstraction: f64, classes: f64) -> PhaseSeconds {
        PhaseSeconds {
            abstraction,
            classes,
            game: (total - abstraction - classes).max(0.0),
        }
    }
}
