//! Every setting of a build, declared once: its key in the file's `abstraction` or
//! `controller` block, its flag of `pwac compile` and `pwac simulate`, the values it accepts,
//! its default, its help and the phase that reads it.
//!
//! Three layers, as ripgrep's flags (definitions, low arguments, high arguments) and ruff's
//! options, configuration and settings:
//!
//! 1. this table, the definitions, which `sema` reads to check a file's value and `cli` to
//!    declare and bound a flag (so the file and the flag accept the same range);
//! 2. the values as written, unresolved: `model::AbstractionSettings` and
//!    `model::ControllerSettings` for the file, `pipeline::Overrides` for the flags;
//! 3. the resolved per-phase configurations, each decided once in `pipeline` (a flag, then the
//!    file, then the default here, [`resolve`]): `abstraction::BuildOptions` (from
//!    `pipeline::plan`) for the abstraction, `refine::RefineOptions` for refinement,
//!    `pipeline::SpecChoice` for the synthesis of a spec.
//!
//! A new setting is an entry here, in [`TABLE`], then one line in each of the three layers
//! (ARCHITECTURE.md, "A new setting").

/// The block of a `.pwa` file that holds a setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Block {
    /// `abstraction for S { … }`.
    Abstraction,
    /// `controller for S { … }`.
    Controller,
}

/// The phase that reads a setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// The uniform A_M (`abstraction::build`).
    Abstraction,
    /// Spec-guided refinement (`refine::refine`).
    Refinement,
    /// The synthesis of a spec (`pipeline::solve_spec`).
    Synthesis,
    /// The whole run of `pwac compile` (its watchdog, `cli::outputs`).
    Run,
}

/// What every setting declares, whatever its values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Meta {
    /// Its key in the file (`None`: a flag only).
    pub key: Option<&'static str>,
    /// The block of the key.
    pub block: Block,
    /// Its long flag without the dashes (`None`: the file only).
    pub flag: Option<&'static str>,
    /// The help of the flag (the first line of `pwac compile --help`'s entry).
    pub doc: &'static str,
    /// The default, said for people (with its number where it has one).
    pub default_doc: &'static str,
    /// The phases that read it.
    pub phases: &'static [Phase],
}

/// A whole-number setting in `min..=max`, the same range for the key and the flag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Whole {
    /// The rest of its declaration.
    pub meta: Meta,
    /// The least value accepted.
    pub min: usize,
    /// The greatest value accepted.
    pub max: usize,
    /// The form of the key, said in the file's diagnostic (`` `order M;` with … ``).
    pub form: &'static str,
}

/// A number setting in `(0, max]`, the same range for the key and the flag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Number {
    /// The rest of its declaration.
    pub meta: Meta,
    /// The greatest value accepted (`f64::INFINITY`: any positive finite number).
    pub max: f64,
    /// The form of the key, said in the file's diagnostic.
    pub form: &'static str,
}

/// A setting with a form of its own (a word, a switch, a split policy, a memory size): its
/// values are checked where it is parsed, said by `meta.doc`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Other {
    /// Its declaration.
    pub meta: Meta,
}

/// The largest state and transition bound, in the file and on the command line: far beyond
/// any memory, so that it refuses only a typing slip.
pub const LIMIT_MAX: usize = 1 << 40;

/// `order M;`, `--order M`.
pub const ORDER: Whole = Whole {
    meta: Meta {
        key: Some("order"),
        block: Block::Abstraction,
        flag: Some("order"),
        doc: "Build A_M of this order (overrides the file's `order`; default 2), at most 1000",
        default_doc: "2",
        phases: &[Phase::Abstraction],
    },
    min: 0,
    max: 1000,
    form: "`order M;` with a whole number M >= 0",
};

/// The order built when neither the flag nor the file asks for one (nor for a precision).
pub const DEFAULT_ORDER: usize = 2;

/// `precision EPS;`, `--precision EPS`.
pub const PRECISION: Number = Number {
    meta: Meta {
        key: Some("precision"),
        block: Block::Abstraction,
        flag: Some("precision"),
        doc: "Build the smallest order M with Gran(A_M) <= EPS (Gran in the infinity norm)",
        default_doc: "– (the order decides)",
        phases: &[Phase::Abstraction],
    },
    max: f64::INFINITY,
    form: "`precision EPS;` with EPS > 0, e.g. `precision 0.5;`",
};

/// `split POLICY;` (the file only).
pub const SPLIT: Other = Other {
    meta: Meta {
        key: Some("split"),
        block: Block::Abstraction,
        flag: None,
        doc: "The split policy: `bisect` or `contract(lambda = L, norm = euclid|inf)`",
        default_doc: "contract(lambda = 0.8, norm = euclid)",
        phases: &[Phase::Abstraction, Phase::Refinement],
    },
};

/// `max_states N;`, `--max-states N`: the uniform A_M's bound, an error beyond it.
pub const MAX_STATES: Whole = Whole {
    meta: Meta {
        key: Some("max_states"),
        block: Block::Abstraction,
        flag: Some("max-states"),
        doc: "Stop with an error instead of building more states than this (default 200,000; \
              with refinement, the state budget when `--refine-max-states` is not given)",
        default_doc: "200,000",
        phases: &[Phase::Abstraction],
    },
    min: 1,
    max: LIMIT_MAX,
    form: "`max_states N;` with a whole number N >= 1",
};

/// The default of [`MAX_STATES`].
pub const DEFAULT_MAX_STATES: usize = 200_000;

/// `max_transitions N;`, `--max-transitions N`: per order of A_M, and refinement's budget.
pub const MAX_TRANSITIONS: Whole = Whole {
    meta: Meta {
        key: Some("max_transitions"),
        block: Block::Abstraction,
        flag: Some("max-transitions"),
        doc: "Stop with an error instead of building more transitions than this in one order \
              (default 2,000,000)",
        default_doc: "2,000,000",
        phases: &[Phase::Abstraction, Phase::Refinement],
    },
    min: 1,
    max: LIMIT_MAX,
    form: "`max_transitions N;` with a whole number N >= 1",
};

/// The default of [`MAX_TRANSITIONS`]. Each transition holds its input set (and, below the
/// last order, its Bisim set) as polytopes, about 1 KB in all while A_M is built, and about
/// 430 bytes of JSON: two million transitions mean a few GB of memory and a JSON file near
/// 1 GB.
pub const DEFAULT_MAX_TRANSITIONS: usize = 2_000_000;

/// `--max-memory SIZE` (the flag only; its default is measured, `resources`).
pub const MAX_MEMORY: Other = Other {
    meta: Meta {
        key: None,
        block: Block::Abstraction,
        flag: Some("max-memory"),
        doc: "Stop with an error before the estimated memory passes SIZE (`4G`, `512M`; default: \
              half of the memory this process may use, `ulimit -v` and cgroup limits included)",
        default_doc: "half of the memory this process may use",
        phases: &[Phase::Abstraction, Phase::Refinement, Phase::Synthesis],
    },
};

/// `refine;`, `--refine`.
pub const REFINE: Other = Other {
    meta: Meta {
        key: Some("refine"),
        block: Block::Abstraction,
        flag: Some("refine"),
        doc: "Spec-guided refinement instead of the uniform A_M: refine only the cells whose \
              refinement can enlarge a controller's winning region (docs/refinement.md)",
        default_doc: "off",
        phases: &[Phase::Refinement],
    },
};

/// `refine_max_states N;`, `--refine-max-states N`: refinement's state budget, where the
/// rounds stop (no error). Without it, `max_states` (flag, then file) is read as the budget,
/// its meaning under refinement before this setting had its own name.
pub const REFINE_MAX_STATES: Whole = Whole {
    meta: Meta {
        key: Some("refine_max_states"),
        block: Block::Abstraction,
        flag: Some("refine-max-states"),
        doc: "With refinement: stop refining at this many states (default 20,000, or \
              `--max-states` when only it is given)",
        default_doc: "20,000",
        phases: &[Phase::Refinement],
    },
    min: 1,
    max: LIMIT_MAX,
    form: "`refine_max_states N;` with a whole number N >= 1",
};

/// The default of [`REFINE_MAX_STATES`].
pub const DEFAULT_REFINE_MAX_STATES: usize = 20_000;

/// `target_coverage P;`, `--target-coverage P`.
pub const TARGET_COVERAGE: Number = Number {
    meta: Meta {
        key: Some("target_coverage"),
        block: Block::Abstraction,
        flag: Some("target-coverage"),
        doc: "With refinement: stop when every controller covers P percent of X (default 100)",
        default_doc: "100",
        phases: &[Phase::Refinement],
    },
    max: 100.0,
    form: "`target_coverage P;` with a percentage 0 < P <= 100, e.g. `target_coverage 90;`",
};

/// The default of [`TARGET_COVERAGE`] (percent of X): refine until every controller covers
/// X, or a budget or the lack of progress stops the rounds.
pub const DEFAULT_TARGET_COVERAGE: f64 = 100.0;

/// `max_seconds T;`, `--max-seconds T`.
pub const MAX_SECONDS: Number = Number {
    meta: Meta {
        key: Some("max_seconds"),
        block: Block::Abstraction,
        flag: Some("max-seconds"),
        doc: "With refinement: start no round after T seconds (default 60; `compile` starts none \
              after 0.9 T). `compile` ends every run, refined or not, within T plus 10 %: one \
              still working at T plus 5 % is stopped with `pwac::cli::out_of_time`, every file \
              already written complete",
        default_doc: "60",
        phases: &[Phase::Refinement, Phase::Run],
    },
    max: 86_400.0,
    form: "`max_seconds T;` with 0 < T <= 86400, e.g. `max_seconds 30;`",
};

/// The default of [`MAX_SECONDS`], for the refinement rounds.
pub const DEFAULT_MAX_SECONDS: f64 = 60.0;

/// `refine_with split|bisim;`, `--refine-with split|bisim`.
pub const REFINE_WITH: Other = Other {
    meta: Meta {
        key: Some("refine_with"),
        block: Block::Abstraction,
        flag: Some("refine-with"),
        doc: "With refinement: how a picked cell is replaced (default split)",
        default_doc: "split",
        phases: &[Phase::Refinement],
    },
};

/// `--no-refine-inputs` (the flag only).
pub const NO_REFINE_INPUTS: Other = Other {
    meta: Meta {
        key: None,
        block: Block::Abstraction,
        flag: Some("no-refine-inputs"),
        doc: "With refinement and an input grid: never refine a cell's input grid, only the cell \
              (docs/refinement.md, \"Input classes\")",
        default_doc: "input grids are refined",
        phases: &[Phase::Refinement],
    },
};

/// `semantics game|paper;`, `--semantics game|paper`.
pub const SEMANTICS: Other = Other {
    meta: Meta {
        key: Some("semantics"),
        block: Block::Controller,
        flag: Some("semantics"),
        doc: "Controller semantics (default: game for LTL specs, paper for region automata)",
        default_doc: "game for LTL specs, paper for region automata",
        phases: &[Phase::Synthesis],
    },
};

/// `inputs grid K;`, `--inputs-grid K`.
pub const INPUTS_GRID: Whole = Whole {
    meta: Meta {
        key: Some("inputs"),
        block: Block::Controller,
        flag: Some("inputs-grid"),
        doc: "Input classes: the cells of a K-per-axis grid of U (1 to 1000, at most 1024 classes)",
        default_doc: "label components",
        phases: &[Phase::Synthesis, Phase::Refinement],
    },
    min: 1,
    max: 1000,
    form: "`inputs grid K;` with a whole number K >= 1",
};

/// Every setting, in the order the file's diagnostics list the keys of a block.
pub const TABLE: &[&Meta] = &[
    &ORDER.meta,
    &PRECISION.meta,
    &SPLIT.meta,
    &MAX_STATES.meta,
    &MAX_TRANSITIONS.meta,
    &REFINE.meta,
    &TARGET_COVERAGE.meta,
    &MAX_SECONDS.meta,
    &REFINE_WITH.meta,
    &REFINE_MAX_STATES.meta,
    &MAX_MEMORY.meta,
    &NO_REFINE_INPUTS.meta,
    &SEMANTICS.meta,
    &INPUTS_GRID.meta,
];

/// The keys of one block, in [`TABLE`]'s order.
pub fn keys(block: Block) -> Vec<&'static str> {
    TABLE
        .iter()
        .filter(|m| m.block == block)
        .filter_map(|m| m.key)
        .collect()
}

/// The one precedence of every setting: the flag, then the file, then the default.
pub fn resolve<T>(flag: Option<T>, file: Option<T>, default: T) -> T {
    flag.or(file).unwrap_or(default)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_flags_are_unique() {
        let mut keys: Vec<(bool, &str)> = TABLE
            .iter()
            .filter_map(|m| m.key.map(|k| (m.block == Block::Abstraction, k)))
            .collect();
        let n = keys.len();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), n, "a key declared twice");
        let mut flags: Vec<&str> = TABLE.iter().filter_map(|m| m.flag).collect();
        let n = flags.len();
        flags.sort();
        flags.dedup();
        assert_eq!(flags.len(), n, "a flag declared twice");
        assert!(TABLE.iter().all(|m| m.key.is_some() || m.flag.is_some()));
    }

    #[test]
    fn defaults_lie_in_their_ranges() {
        for (s, d) in [
            (ORDER, DEFAULT_ORDER),
            (MAX_STATES, DEFAULT_MAX_STATES),
            (MAX_TRANSITIONS, DEFAULT_MAX_TRANSITIONS),
            (REFINE_MAX_STATES, DEFAULT_REFINE_MAX_STATES),
        ] {
            assert!((s.min..=s.max).contains(&d), "{:?}", s.meta.key);
        }
        for (s, d) in [
            (TARGET_COVERAGE, DEFAULT_TARGET_COVERAGE),
            (MAX_SECONDS, DEFAULT_MAX_SECONDS),
        ] {
            assert!(d > 0.0 && d <= s.max, "{:?}", s.meta.key);
        }
    }

    #[test]
    fn resolve_is_flag_then_file_then_default() {
        assert_eq!(resolve(Some(1), Some(2), 3), 1);
        assert_eq!(resolve(None, Some(2), 3), 2);
        assert_eq!(resolve(None, None, 3), 3);
    }
}
