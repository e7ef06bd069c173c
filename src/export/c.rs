//! The C99 target of `pwac export c` (docs/export.md): a header with the API, a source with
//! the const tables and the step, and (`--main`) a small program on stdin/stdout. The code
//! uses no heap and no header but `<math.h>` (for `isfinite`); every table is `static const`,
//! so it can live in flash. Plain formatting: the output is a few fixed functions around
//! tables, which a C code-generation crate would not make shorter or safer.
//!
//! The step locates `x` as `pwac simulate --controller` does on the same file: every row
//! `a·x <= b + LOCATE_TOL`, summed in coordinate order; among the cells that hold `x` (with,
//! for `game`, an entry at `δ(q, L(cell))`), the entry of least rank, the first cell on ties.

use super::tables::{Semantics, Tables, LOCATE_TOL};
use super::{c_main, ExportError};
use crate::document::ControllerDoc;
use std::fmt::Write as _;

/// What to write besides the header and the source.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Options {
    /// Also write `<name>_main.c`, the stdin/stdout program.
    pub main: bool,
}

/// A file to write, by its name in the output directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CFile {
    /// Its name (`<system>_<spec>.h`, …).
    pub name: String,
    /// Its text.
    pub text: String,
}

/// The export of one controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Export {
    /// The files, header first.
    pub files: Vec<CFile>,
    /// The tables they hold.
    pub tables: Tables,
    /// Bytes of the const tables where `unsigned long` has 8 bytes (LP64; the program's
    /// `<name>_table_bytes` is the figure of its own platform).
    pub table_bytes: usize,
}

/// The C types and counts the tables are written with.
pub(super) struct Layout {
    /// The identifier prefix of the API (`<system>_<spec>`, made a C identifier).
    pub id: String,
    /// The same in capitals, for macros.
    pub upper: String,
    n_cells: usize,
    n_rows: usize,
    n_entries: usize,
    n_letters: usize,
    /// The DFA's "no state" (its number of states, or past the largest `q`).
    none_q: usize,
    row_t: CType,
    entry_t: CType,
    q_t: CType,
    rank_t: CType,
    letter_t: CType,
}

/// An unsigned C type: its name and its size on LP64.
#[derive(Debug, Clone, Copy)]
struct CType(&'static str, usize);

/// The smallest of `unsigned char`, `unsigned short`, `unsigned long` that holds `max`
/// (C guarantees them 8, 16 and 32 bits).
fn ctype(max: usize) -> CType {
    if max <= usize::from(u8::MAX) {
        CType("unsigned char", 1)
    } else if max <= usize::from(u16::MAX) {
        CType("unsigned short", 2)
    } else {
        CType("unsigned long", 8)
    }
}

/// `s` made a C identifier: every other character an underscore, a leading digit prefixed.
fn c_ident(s: &str) -> String {
    let mut id: String = s
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if !id.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        id.insert_str(0, "pwac_");
    }
    id
}

/// Text safe inside a C comment: ASCII, no comment end.
fn comment(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii() && !c.is_ascii_control() {
                c
            } else {
                '?'
            }
        })
        .collect::<String>()
        .replace("*/", "* /")
}

/// A double as a C literal that reads back to the same value (Rust's shortest round-trip
/// form: `0.5`, `1.0`, `1e-7`).
fn lit(x: f64) -> String {
    format!("{x:?}")
}

impl Layout {
    fn of(t: &Tables) -> Layout {
        let id = c_ident(&format!("{}_{}", t.system, t.spec));
        let max_q = t.entries.iter().map(|e| e.q).max().unwrap_or(0);
        let none_q = t.n_states.max(max_q + 1);
        Layout {
            upper: id.to_ascii_uppercase(),
            id,
            n_cells: t.cells.len(),
            n_rows: t.n_rows(),
            n_entries: t.entries.len(),
            n_letters: t.letters.len(),
            none_q,
            row_t: ctype(t.n_rows()),
            entry_t: ctype(t.entries.len()),
            q_t: ctype(none_q),
            rank_t: ctype(t.entries.iter().map(|e| e.rank).max().unwrap_or(0)),
            letter_t: ctype(t.letters.len()),
        }
    }

    /// The tables' bytes on LP64 (placeholders included: C has no empty arrays).
    fn table_bytes(&self, t: &Tables) -> usize {
        let (n, m) = (t.state_variables.len(), t.input_variables.len());
        let rows = self.n_rows.max(1);
        let entries = self.n_entries.max(1);
        let mut bytes = (self.n_cells + 1) * (self.row_t.1 + self.entry_t.1)
            + rows * (n + 1) * 8
            + entries * (self.q_t.1 + self.rank_t.1);
        if m > 0 {
            bytes += entries * m * 8;
        }
        if t.semantics == Semantics::Game {
            bytes += self.n_cells.max(1) * self.letter_t.1
                + self.n_letters.max(1) * t.n_states.max(1) * self.q_t.1;
        }
        bytes
    }
}

/// Exports a controller document as C (see the module's doc).
pub fn export(doc: &ControllerDoc, opts: Options) -> Result<Export, ExportError> {
    let t = Tables::from_doc(doc)?;
    let l = Layout::of(&t);
    let table_bytes = l.table_bytes(&t);
    let mut files = vec![
        CFile {
            name: format!("{}.h", l.id),
            text: header(&t, &l, table_bytes),
        },
        CFile {
            name: format!("{}.c", l.id),
            text: source(&t, &l),
        },
    ];
    if opts.main {
        files.push(CFile {
            name: format!("{}_main.c", l.id),
            text: c_main::program(&t, &l.id, &l.upper),
        });
    }
    Ok(Export {
        files,
        tables: t,
        table_bytes,
    })
}

/// The provenance lines shared by the files' banners.
fn provenance(t: &Tables) -> String {
    let mut s = format!(
        " * Generated by pwac {} (`pwac export c`) from the controller of spec `{}` on system\n * `{}`; do not edit, export again.\n",
        env!("CARGO_PKG_VERSION"),
        comment(&t.spec),
        comment(&t.system)
    );
    if let Some(f) = &t.formula {
        let _ = writeln!(s, " * Formula: {}", comment(f));
    }
    if let Some(fp) = &t.fingerprint {
        let _ = writeln!(
            s,
            " * Fingerprints: system {}, spec {}, settings {}.",
            comment(&fp.system),
            comment(&fp.spec),
            comment(&fp.settings)
        );
    }
    s
}

fn header(t: &Tables, l: &Layout, table_bytes: usize) -> String {
    let (id, up) = (&l.id, &l.upper);
    let vars = |v: &[String]| {
        if v.is_empty() {
            "(none)".to_string()
        } else {
            comment(&v.join(", "))
        }
    };
    let memory = match t.semantics {
        Semantics::Game => "Game semantics: the controller steps its DFA state q on the regions of the\n * cell of each state it is given, q := delta(q, L(cell)), from the initial state at the\n * first step.",
        Semantics::Paper => "Paper semantics: each cell's entry of least q; no DFA state is carried.",
    };
    format!(
        r#"/* {id}.h: a pwac controller as C99 (docs/export.md).
{prov} *
 * The controller: {cells} winning cells, {entries} entries, {rows} inequalities.
 * {memory}
 * State x = ({xs}); input u = ({us}).
 * Tables: {table_bytes} bytes with an 8-byte unsigned long ({id}_table_bytes gives this
 * platform's figure).
 *
 * API (no heap; the tables are const; one {id}_ctrl per controlled plant):
 *   {id}_ctrl c;  {id}_init(&c);
 *   each sampling step: status = {id}_step(&c, x, u);
 *     {up}_INPUT    x lies in a winning cell: u holds the input to apply now;
 *     {up}_GOAL     the entry found has rank 0, the spec is met: nothing to apply (u untouched);
 *     {up}_OUTSIDE  x lies in no winning cell (or is not finite): no guarantee is
 *       left; u and the controller's state are untouched ({id}_init starts again).
 * Location: x is in the cell {{x : A x <= b}} when every row has a.x <= b + {tol} (the
 * tolerance of pwac's replay; rows are summed in coordinate order). Among the cells that
 * hold x (and, for game, have an entry at their q), the entry of least rank wins, the first
 * cell on ties. The input is the entry's u: the Chebyshev centre of its first allowed input
 * polytope, the input `pwac simulate` applies. Cell numbers are positions in the
 * controller file's `cells`.
 */
#ifndef {up}_H
#define {up}_H

/** State dimension. */
#define {up}_NX {nx}
/** Input dimension. */
#define {up}_NU {nu}

/** Status: the spec is met (rank 0). */
#define {up}_GOAL 0
/** Status: an input was written to u. */
#define {up}_INPUT 1
/** Status: x is in no winning cell. */
#define {up}_OUTSIDE 2

/** The controller's memory. */
typedef struct {{
    /** 0 until a step located x (then q, cell and rank are those of the last such step). */
    int started;
    /** The DFA state of the entry located last. */
    unsigned long q;
    /** Its cell (a position in the controller file's `cells`). */
    unsigned long cell;
    /** Its rank: steps left to the goal. */
    unsigned long rank;
}} {id}_ctrl;

/** Resets the controller: the next step is the first of a run. */
void {id}_init({id}_ctrl *c);

/** One step from state x ({up}_NX doubles); writes {up}_NU doubles to u on {up}_INPUT. */
int {id}_step({id}_ctrl *c, const double *x, double *u);

/** Bytes of the const tables on this platform. */
extern const unsigned long {id}_table_bytes;

#endif /* {up}_H */
"#,
        prov = provenance(t),
        cells = l.n_cells,
        entries = l.n_entries,
        rows = l.n_rows,
        xs = vars(&t.state_variables),
        us = vars(&t.input_variables),
        tol = lit(LOCATE_TOL),
        nx = t.state_variables.len(),
        nu = t.input_variables.len(),
    )
}

/// `static const T name[len] = { … };` with `items` one per line (a placeholder `0` when
/// empty: C has no empty arrays).
fn table(out: &mut String, decl: &str, items: &[String], placeholder: &str) {
    let _ = writeln!(out, "static const {decl} = {{");
    if items.is_empty() {
        let _ = writeln!(out, "    {placeholder} /* placeholder: no item */");
    }
    for it in items {
        let _ = writeln!(out, "    {it},");
    }
    out.push_str("};\n\n");
}

fn source(t: &Tables, l: &Layout) -> String {
    let (id, up) = (&l.id, &l.upper);
    let n = t.state_variables.len();
    let m = t.input_variables.len();
    let mut s = format!(
        "/* {id}.c: the tables and the step of {id}.h (docs/export.md).\n{} */\n#include <math.h>\n\n#include \"{id}.h\"\n\n",
        provenance(t)
    );
    let _ = writeln!(s, "#define N_CELLS {}UL", l.n_cells);
    let _ = writeln!(s, "#define LOCATE_TOL {}\n", lit(LOCATE_TOL));
    // Rows.
    let mut starts = Vec::with_capacity(l.n_cells + 1);
    let (mut rows_a, mut rows_b) = (Vec::new(), Vec::new());
    for (i, c) in t.cells.iter().enumerate() {
        starts.push(format!(
            "{} /* cell {i} `{}` */",
            rows_b.len(),
            comment(&c.name)
        ));
        for (a, b) in c.a.iter().zip(&c.b) {
            let row: Vec<String> = a.iter().map(|&x| lit(x)).collect();
            rows_a.push(format!("{{{}}}", row.join(", ")));
            rows_b.push(lit(*b));
        }
    }
    starts.push(rows_b.len().to_string());
    let zero_row = format!("{{{}}}", vec!["0.0"; n].join(", "));
    table(
        &mut s,
        &format!("{} row_start[N_CELLS + 1]", l.row_t.0),
        &starts,
        "0",
    );
    table(
        &mut s,
        &format!("double row_a[{}][{up}_NX]", l.n_rows.max(1)),
        &rows_a,
        &zero_row,
    );
    table(
        &mut s,
        &format!("double row_b[{}]", l.n_rows.max(1)),
        &rows_b,
        "0.0",
    );
    // Entries.
    let mut estarts: Vec<String> = t
        .cells
        .iter()
        .map(|c| c.entries.start.to_string())
        .collect();
    estarts.push(l.n_entries.to_string());
    let qs: Vec<String> = t.entries.iter().map(|e| e.q.to_string()).collect();
    let ranks: Vec<String> = t.entries.iter().map(|e| e.rank.to_string()).collect();
    let ne = l.n_entries.max(1);
    table(
        &mut s,
        &format!("{} entry_start[N_CELLS + 1]", l.entry_t.0),
        &estarts,
        "0",
    );
    table(&mut s, &format!("{} entry_q[{ne}]", l.q_t.0), &qs, "0");
    table(
        &mut s,
        &format!("{} entry_rank[{ne}]", l.rank_t.0),
        &ranks,
        "0",
    );
    let mut sizes = vec![
        "row_start",
        "row_a",
        "row_b",
        "entry_start",
        "entry_q",
        "entry_rank",
    ];
    if m > 0 {
        let us: Vec<String> = t
            .entries
            .iter()
            .map(|e| {
                let u: Vec<String> = if e.u.is_empty() {
                    vec!["0.0".to_string(); m]
                } else {
                    e.u.iter().map(|&x| lit(x)).collect()
                };
                format!("{{{}}}", u.join(", "))
            })
            .collect();
        let zero_u = format!("{{{}}}", vec!["0.0"; m].join(", "));
        table(
            &mut s,
            &format!("double entry_u[{ne}][{up}_NU]"),
            &us,
            &zero_u,
        );
        sizes.push("entry_u");
    }
    if t.semantics == Semantics::Game {
        dfa_tables(&mut s, t, l);
        sizes.extend(["cell_letter", "dfa_next"]);
    }
    let sum: Vec<String> = sizes.iter().map(|n| format!("sizeof {n}")).collect();
    let _ = writeln!(
        s,
        "const unsigned long {id}_table_bytes = (unsigned long)({});\n",
        sum.join(" + ")
    );
    s.push_str(&step_code(t, l));
    s
}

/// `game`: each cell's letter and the DFA's step on each letter.
fn dfa_tables(s: &mut String, t: &Tables, l: &Layout) {
    let _ = writeln!(s, "#define N_Q {}UL", l.none_q);
    match t.initial {
        Some(q0) => {
            let _ = writeln!(s, "#define HAS_INITIAL 1\n#define INITIAL_Q {q0}UL\n");
        }
        None => s.push_str("#define HAS_INITIAL 0\n#define INITIAL_Q 0UL\n\n"),
    }
    let letters: Vec<String> = t.cells.iter().map(|c| c.letter.to_string()).collect();
    table(
        s,
        &format!("{} cell_letter[{}]", l.letter_t.0, l.n_cells.max(1)),
        &letters,
        "0",
    );
    let rows: Vec<String> = t
        .next
        .iter()
        .zip(&t.letters)
        .map(|(row, labels)| {
            let qs: Vec<String> = row
                .iter()
                .map(|q| q.map_or("N_Q".to_string(), |q| q.to_string()))
                .collect();
            format!(
                "{{{}}} /* {{{}}} */",
                qs.join(", "),
                comment(&labels.join(", "))
            )
        })
        .collect();
    let width = t.n_states.max(1);
    let placeholder = format!("{{{}}}", vec!["N_Q"; width].join(", "));
    let _ = writeln!(
        s,
        "/* dfa_next[letter][q]: the DFA state after q on a cell of that letter (N_Q: none). */"
    );
    table(
        s,
        &format!("{} dfa_next[{}][{width}]", l.q_t.0, l.n_letters.max(1)),
        &rows,
        &placeholder,
    );
}

/// `in_cell`, the init and the step.
fn step_code(t: &Tables, l: &Layout) -> String {
    let (id, up) = (&l.id, &l.upper);
    let game = t.semantics == Semantics::Game;
    let (prev_decl, prev_init, pick) = if game {
        (
            "    unsigned long prev;\n",
            "    if (!c->started && !HAS_INITIAL) {\n        return ".to_string()
                + up
                + "_OUTSIDE;\n    }\n    prev = c->started ? c->q : INITIAL_Q;\n",
            "        q = dfa_next[cell_letter[i]][prev];\n        if (q == N_Q) {\n            continue;\n        }\n        for (k = entry_start[i]; k != entry_start[i + 1] && entry_q[k] != q; ++k) {\n        }\n",
        )
    } else {
        (
            "",
            String::new(),
            "        /* paper: the cell's entry of least q. */\n        k = entry_start[i];\n",
        )
    };
    let q_decl = if game {
        "        unsigned long q;\n"
    } else {
        ""
    };
    let copy = if t.input_variables.is_empty() {
        "    (void)u;\n".to_string()
    } else {
        format!("    for (j = 0; j != {up}_NU; ++j) {{\n        u[j] = entry_u[best][j];\n    }}\n")
    };
    format!(
        r#"/* Does x lie in cell i: a.x <= b + LOCATE_TOL on each of its rows? */
static int in_cell(unsigned long i, const double *x)
{{
    unsigned long r, j;
    for (r = row_start[i]; r != row_start[i + 1]; ++r) {{
        double v = 0.0;
        for (j = 0; j != {up}_NX; ++j) {{
            v += row_a[r][j] * x[j];
        }}
        if (!(v <= row_b[r] + LOCATE_TOL)) {{
            return 0;
        }}
    }}
    return 1;
}}

void {id}_init({id}_ctrl *c)
{{
    c->started = 0;
    c->q = 0;
    c->cell = 0;
    c->rank = 0;
}}

int {id}_step({id}_ctrl *c, const double *x, double *u)
{{
    unsigned long i, j, k;
    unsigned long best = 0, best_cell = 0;
    int found = 0;
{prev_decl}    for (j = 0; j != {up}_NX; ++j) {{
        if (!isfinite(x[j])) {{
            return {up}_OUTSIDE;
        }}
    }}
{prev_init}    for (i = 0; i != N_CELLS; ++i) {{
{q_decl}        if (!in_cell(i, x)) {{
            continue;
        }}
{pick}        if (k == entry_start[i + 1]) {{
            continue;
        }}
        if (!found || entry_rank[k] < entry_rank[best]) {{
            found = 1;
            best = k;
            best_cell = i;
        }}
    }}
    if (!found) {{
        return {up}_OUTSIDE;
    }}
    c->started = 1;
    c->q = entry_q[best];
    c->cell = best_cell;
    c->rank = entry_rank[best];
    if (entry_rank[best] == 0) {{
        return {up}_GOAL;
    }}
{copy}    return {up}_INPUT;
}}
"#
    )
}
