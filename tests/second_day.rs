//! What a new user hit on a second day with pwac (the findings of issue 23 that are not
//! diagnostics of the front end; those are in the error corpus, `tests/err/`): a model in SI
//! units, the numbering of a spec's propositions, the flags that only some runs read, the
//! size of the outputs.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::day_support;

use day_support::model;
use pwac::abstraction::Abstraction;
use pwac::model::Semantics;
use pwac::pipeline::{plan, synthesize_spec, Overrides};
use std::path::PathBuf;
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    day_support::tmp("second_day", name)
}

/// Runs `pwac ARGS…` on a file holding `src`; the exit code, stdout and stderr.
fn pwac(name: &str, src: &str, args: &[&str]) -> (i32, String, String) {
    let path = tmp(name);
    std::fs::write(&path, src).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_pwac"));
    for a in args {
        if *a == "FILE" {
            cmd.arg(&path);
        } else {
            cmd.arg(a);
        }
    }
    let o = cmd.output().expect("pwac runs");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A valve: a chamber pressure `p` and a stroke `s`, in the units `(pu, su)` (Pa and m:
/// `(1, 1)`; kPa and mm: `(1e-3, 1e3)`). Every number of the model is converted, so the two
/// files describe one system.
fn valve(pu: f64, su: f64, order: usize) -> String {
    // x' = A x + B u + f with x = (p, s): A12 maps a stroke to a pressure, so it scales by
    // pu / su; B and f scale as the row's variable.
    // Decimal text of a number, without the product's last-digit noise (0.05 * 1e3 prints
    // as 50.00000000000001).
    let d = |v: f64| format!("{}", (v * 1e9).round() / 1e9);
    let (a1, a2) = (d(4e6 * pu / su), d(2e6 * pu / su));
    format!(
        "system valve {{
            state p in [0, {pmax}], s in [0, {smax}];
            input u in [-1, 1];
            mode closing on {{ s <= {shalf} }} {{ x' = [0.9 {a1}; 0 0.8] x + [{bp}; {bs}] u; }}
            mode opening on {{ s >= {shalf} }} {{ x' = [0.8 {a2}; 0 0.9] x + [{bp}; {bs}] u + [0; {fs}]; }}
            region low = {{ p <= {plow} }};
            region open = {{ s >= {sopen} }};
        }}
        spec reach_low for valve = !open U low;
        abstraction for valve {{ order {order}; split contract(lambda = 0.8, norm = inf); }}",
        pmax = d(2e6 * pu),
        smax = d(0.05 * su),
        shalf = d(0.025 * su),
        bp = d(1e5 * pu),
        bs = d(0.005 * su),
        fs = d(0.002 * su),
        plow = d(5e5 * pu),
        sopen = d(0.04 * su),
    )
}

fn built(src: &str) -> (pwac::model::Program, Abstraction) {
    let p = model(src);
    let sys = &p.systems[0];
    let abs = pwac::abstraction::build(sys, &plan(&Overrides::default(), sys)).expect("builds");
    (p, abs)
}

/// Item 1: the same valve in Pa and m (the stroke's range is 4e7 times smaller than the
/// largest pressure) and in kPa and mm passes the checks and gives the same A_M up to the
/// scaling: the same cells (modes, labels, boxes scaled by (1e-3, 1e3) to 1e-4 of a range,
/// volumes), the same transitions, and the same coverage of the same spec.
#[test]
fn a_model_in_si_units_gives_the_abstraction_of_the_model_in_kpa_and_mm() {
    // Order 1 (44 cells) and order 2 (673 cells, 84,152 transitions). At order 2 the SI
    // build used to lack 4 transitions: intersections 1.7e-6 m thin along the stroke, judged
    // at the pressure's rounding (the SI axes are 4e7 apart, so that build now runs in
    // per-axis scaled coordinates, `abstraction::scaled`).
    for order in [1, 2] {
        same_up_to_scaling(order);
    }
}

fn same_up_to_scaling(order: usize) {
    let (si_p, si) = built(&valve(1.0, 1.0, order));
    let (k_p, k) = built(&valve(1e-3, 1e3, order));
    assert_eq!(si.cells.len(), k.cells.len());
    assert!(
        si.cells.len() > 20,
        "a real cover: {} cells",
        si.cells.len()
    );
    // Stable names hash the cells' quantised geometry, so they depend on the units: cells are
    // matched by mode, labels and vertices instead, the vertices in fractions of X's ranges
    // (2e6 Pa, 0.05 m; 2000 kPa, 50 mm). The planar vertices agree to about 1e-15 of a range
    // (an LP's bounding box over rows that mix coefficients 1e7 apart would be off by a few
    // 1e-5).
    let shape = |c: &pwac::abstraction::Cell, range: [f64; 2]| -> Vec<[f64; 2]> {
        let mut v: Vec<[f64; 2]> = pwac::abstraction::vertices_of(&c.poly)
            .unwrap()
            .iter()
            .map(|p| [p[0] / range[0], p[1] / range[1]])
            .collect();
        v.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        v
    };
    // The largest distance from a vertex of one list to the nearest vertex of the other.
    let dev = |a: &[[f64; 2]], b: &[[f64; 2]]| {
        let one = |x: &[[f64; 2]], y: &[[f64; 2]]| {
            x.iter()
                .map(|p| {
                    y.iter()
                        .map(|q| (p[0] - q[0]).abs().max((p[1] - q[1]).abs()))
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(0.0, f64::max)
        };
        one(a, b).max(one(b, a))
    };
    let si_shape: Vec<Vec<[f64; 2]>> = si.cells.iter().map(|c| shape(c, [2e6, 0.05])).collect();
    let mut worst = 0.0f64;
    let to_si: Vec<usize> = k
        .cells
        .iter()
        .map(|c| {
            let b = shape(c, [2e3, 50.0]);
            let (i, d) = si
                .cells
                .iter()
                .enumerate()
                .filter(|(_, s)| s.mode == c.mode && s.labels == c.labels)
                .map(|(i, _)| (i, dev(&si_shape[i], &b)))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .expect("a cell of the same mode and labels");
            assert!(d < 1e-9, "no SI cell like {b:?}: nearest {:?}", si_shape[i]);
            worst = worst.max(d);
            i
        })
        .collect();
    let mut seen = to_si.clone();
    seen.sort();
    seen.dedup();
    assert_eq!(seen.len(), si.cells.len(), "one SI cell per kPa/mm cell");
    eprintln!("order {order}: largest vertex deviation {worst:e} of a range");
    for (j, &i) in to_si.iter().enumerate() {
        // Volumes in Pa·m and kPa·mm are equal: the units' factors cancel.
        let (a, b) = (si.cells[i].volume, k.cells[j].volume);
        assert!(
            (a - b).abs() <= 1e-4 * a.abs().max(b.abs()),
            "volume {a} vs {b}"
        );
    }
    let mut from_k: Vec<(usize, usize)> = k
        .transitions
        .iter()
        // The remainder, if any, has the id after the cells in both.
        .map(|t| {
            let id = |c: usize| to_si.get(c).copied().unwrap_or(c);
            (id(t.from), id(t.to))
        })
        .collect();
    from_k.sort();
    let mut from_si: Vec<(usize, usize)> = si.transitions.iter().map(|t| (t.from, t.to)).collect();
    from_si.sort();
    assert_eq!(from_si, from_k);
    assert_eq!(si.remainder, k.remainder);
    let coverage = |p: &pwac::model::Program, abs: &Abstraction| {
        let (c, _) = synthesize_spec(&p.systems[0], abs, &p.specs[0], Semantics::Game, None)
            .expect("synthesises");
        (c.coverage, c.realizable)
    };
    let (c_si, c_k) = (coverage(&si_p, &si), coverage(&k_p, &k));
    assert!(c_si.0 > 0.1, "something is controlled: {c_si:?}");
    // Equal but for the SI geometry's rounding (measured: 1.5e-8).
    assert!((c_si.0 - c_k.0).abs() < 1e-6, "{c_si:?} vs {c_k:?}");
    assert_eq!(c_si.1, c_k.1);
}

/// Item 1: a range the tolerances cannot serve is a coded error before any geometry, with
/// a rescaling hint (it was "X is unbounded" from 1e15 on, "X is empty or flat" before).
#[test]
fn ranges_too_far_apart_are_an_error_that_says_so() {
    let (code, _, err) = pwac(
        "axis.pwa",
        "system v { state p in [0, 1e15], s in [0, 2]; mode m on { s <= 2 } { x' = 0.5 x; } }",
        &["check", "FILE"],
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("pwac::lower::axis_ranges"), "{err}");
    assert!(err.contains("rescale"), "{err}");
    let (code, _, err) = pwac(
        "axis_ok.pwa",
        "system v { state p in [0, 1e7], s in [0, 2]; mode m on { s <= 2 } { x' = 0.5 x; } }",
        &["check", "FILE"],
    );
    assert_eq!(code, 0, "{err}");
}

/// A 1-D system of `n` unit regions `r0..` over `[0, n]` (declared in reverse when
/// `reversed`) whose states move one region up per step, to `r(n-1)` and out of X.
fn many_regions(n: usize, spec: &str, reversed: bool) -> String {
    let mut regions: Vec<String> = (0..n)
        .map(|i| format!("region r{i} = {{ {i} <= x <= {} }};\n", i + 1))
        .collect();
    if reversed {
        regions.reverse();
    }
    let regions = regions.concat();
    format!(
        "system line {{ state x in [0, {n}];
           {regions}
           mode m on {{ x <= {n} }} {{ x' = x + 1; }} }}
         spec s for line = {spec};
         abstraction for line {{ order 0; }}"
    )
}

/// Item 6: a spec may use any region of a system, not only the first 64: it is numbered over
/// the regions it uses once one of them is past the 64th. `F r69` then has the controller it
/// has when `r69` is declared first (and numbered among all the regions).
#[test]
fn a_spec_may_use_the_seventieth_region() {
    let solve = |reversed: bool| {
        let (p, abs) = built(&many_regions(70, "F r69", reversed));
        synthesize_spec(&p.systems[0], &abs, &p.specs[0], Semantics::Game, None)
            .expect("a region past the 64th is fine")
    };
    let (late, late_dfa) = solve(false);
    let (first, first_dfa) = solve(true);
    assert_eq!(late_dfa.propositions, vec!["r69".to_string()]);
    assert_eq!(
        first_dfa.propositions.len(),
        70,
        "the full numbering when it fits"
    );
    assert!(late.realizable && first.realizable);
    assert!(
        (late.coverage - 1.0).abs() < 1e-9,
        "every state reaches r69: {}",
        late.coverage
    );
    assert!((late.coverage - first.coverage).abs() < 1e-12);
    assert_eq!(late.entries.len(), first.entries.len());
}

/// Item 6: more than 64 distinct regions in one spec is still an error, and it points at
/// the first region past the limit.
#[test]
fn a_spec_over_sixty_five_regions_is_an_error_with_a_span() {
    let spec = (0..65)
        .map(|i| format!("r{i}"))
        .collect::<Vec<_>>()
        .join(" | ");
    let spec = format!("F ({spec})");
    let (code, _, err) = pwac(
        "props.pwa",
        &many_regions(70, &spec, false),
        &["check", "FILE"],
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("pwac::ltl::too_many_propositions"), "{err}");
    assert!(
        err.contains("proposition number 64"),
        "a label on `r64`: {err}"
    );
}

/// A 1-D thermostat with two systems' worth of file: `a` and a second system `b`.
const TWO_SYSTEMS: &str = "
system a { state x in [0, 4]; input u in [-1, 1]; region g = { x <= 1 };
           mode m on { x <= 4 } { x' = 0.5 x + u; } }
system b { state y in [0, 4]; input v in [-1, 1]; region h = { y <= 1 };
           mode n on { y <= 4 } { x' = 0.5 x + v; } }
spec reach_a for a = F g;
spec reach_b for b = F h;
";

/// Item 7: `--max-states` bounds X_0 too (`--order 0 --max-states 1` built 4 states and
/// exited 0).
#[test]
fn max_states_bounds_order_zero() {
    let out = tmp("max_states_out");
    let (code, _, err) = pwac(
        "max_states.pwa",
        TWO_SYSTEMS,
        &[
            "compile",
            "FILE",
            "--order",
            "0",
            "--max-states",
            "1",
            "--emit",
            "none",
            "--out-dir",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("pwac::abstraction::too_many_states"), "{err}");
    assert!(err.contains("order 0 of `a` has 2 states"), "{err}");
}

/// Issue 24: the file's `max_states` bounds X_0 as the flag does, in `compile` and in
/// `simulate` (which builds as `compile` does), with the same coded error.
#[test]
fn the_files_max_states_bounds_order_zero() {
    let out = tmp("max_states_file_out");
    let src = format!("{TWO_SYSTEMS}\nabstraction for a {{ order 0; max_states 1; }}\n");
    let runs: [&[&str]; 2] = [
        &[
            "compile",
            "FILE",
            "--spec",
            "reach_a",
            "--emit",
            "none",
            "--out-dir",
            out.to_str().unwrap(),
        ],
        &["simulate", "FILE", "--spec", "reach_a", "--from", "3"],
    ];
    for args in runs {
        let (code, _, err) = pwac("max_states_file.pwa", &src, args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(
            err.contains("pwac::abstraction::too_many_states"),
            "{args:?}: {err}"
        );
        assert!(
            err.contains("order 0 of `a` has 2 states"),
            "{args:?}: {err}"
        );
    }
}

/// Item 7: the flags that only refinement reads are warned about without `--refine` (not
/// `--max-seconds`, which bounds every `compile` run), and `--spec X` builds only the system
/// of X.
#[test]
fn refinement_flags_warn_without_refine_and_spec_builds_one_system() {
    let out = tmp("flags_out");
    let (code, stdout, err) = pwac(
        "flags.pwa",
        TWO_SYSTEMS,
        &[
            "compile",
            "FILE",
            "--order",
            "1",
            "--max-seconds",
            "5",
            "--refine-with",
            "bisim",
            "--spec",
            "reach_b",
            "--emit",
            "none",
            "--out-dir",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning: `--refine-with` is read only by spec-guided refinement, and system `b` is built uniformly"),
        "{err}"
    );
    assert!(stdout.contains("system `b`"), "{stdout}");
    assert!(!stdout.contains("system `a`"), "only b is built: {stdout}");
    assert!(!err.contains("system `a`"), "{err}");
}

/// Item 8: `--order -1` is an out-of-range value, not clap's `-- -1` tip.
#[test]
fn a_negative_order_is_a_value_error() {
    let (code, _, err) = pwac(
        "neg.pwa",
        TWO_SYSTEMS,
        &["compile", "FILE", "--order", "-1"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(!err.contains("-- -1"), "{err}");
    assert!(err.contains("'-1'") && err.contains("--order"), "{err}");
}

/// Item 8: a coefficient of 1e300 sends every state out of X; the hint says that no order,
/// refinement or input grid helps (it said "raise the order" and "refine the inputs").
#[test]
fn a_model_whose_states_all_leave_x_says_that_no_order_helps() {
    let src = "system s {
        state x1 in [0, 10], x2 in [0, 10];
        input u in [-1, 1];
        mode m on { x1 <= 10 } { x' = [1e300 0; 0 1] x + [1; 1] u; }
        region goal = { x1 <= 1 };
    }
    spec reach for s = F goal;";
    let out = tmp("huge_out");
    let (code, stdout, err) = pwac(
        "huge.pwa",
        src,
        &[
            "compile",
            "FILE",
            "--order",
            "2",
            "--emit",
            "none",
            "--out-dir",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("coverage 0.00 %"), "{stdout}");
    assert!(
        stdout.contains("hint: no cell of X is left: under every mode and every input, almost every state of `s` leaves X in one step; no order, refinement or input grid can change that"),
        "{stdout}"
    );
    assert!(!stdout.contains("raise the order"), "{stdout}");
}

/// Item 8: an unclosed `(` in `pwac ltl` is named, not "close every `{`".
#[test]
fn an_unclosed_parenthesis_in_a_formula_is_named() {
    let o = Command::new(env!("CARGO_BIN_EXE_pwac"))
        .args(["ltl", "F (p & q"])
        .output()
        .expect("pwac runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("pwac::syntax::unexpected_eof"), "{err}");
    assert!(
        err.contains("inside the `(` opened at line 1, column 3: close it with `)`"),
        "{err}"
    );
}

/// Item 5: with the default formats, an abstraction whose DOT would pass `--warn-size` is
/// written as JSON only, after a note that gives the DOT's size (its lines of states and
/// transitions, counted from the names); an explicit `--emit` writes what it names.
#[test]
fn a_large_output_is_written_as_json_only_with_a_note() {
    let src = "system t { state x in [0, 20]; input h in [0, 1]; region comfy = { 9 <= x <= 11 };
                 mode heat on { x <= 20 } { x' = 0.9 x + 1.5 h + 0.5; } }
               spec warm for t = F comfy;
               abstraction for t { order 2; }";
    let compile = |dir: &PathBuf, emit: &[&str]| {
        let mut args = vec!["compile", "FILE", "--warn-size", "0", "--out-dir"];
        args.push(dir.to_str().unwrap());
        args.extend_from_slice(emit);
        let (code, _, err) = pwac("size.pwa", src, &args);
        assert_eq!(code, 0, "{err}");
        err
    };
    let small = tmp("size_small");
    let err = compile(&small, &[]);
    let mut names: Vec<String> = std::fs::read_dir(&small)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let json = [
        "t.abstraction.json",
        "t.warm.automaton.json",
        "t.warm.controller.json",
    ];
    assert_eq!(names, json);
    assert!(
        err.contains("writing the JSON files only; `--emit json,dot,svg` writes every format"),
        "{err}"
    );
    let bytes: usize = err
        .split(" bytes, ")
        .next()
        .and_then(|h| h.rsplit('(').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no size in {err}"));
    let full = tmp("size_full");
    compile(&full, &["--emit", "json,dot,svg"]);
    let dot = std::fs::metadata(full.join("t.abstraction.dot"))
        .unwrap()
        .len() as usize;
    // The estimate counts the node and edge lines; the header and the last line add little.
    assert!(
        bytes <= dot && dot < bytes + 200,
        "estimate {bytes}, DOT {dot} bytes"
    );
    assert!(bytes > 1000, "a real DOT: {bytes} bytes");
    assert!(full.join("t.warm.svg").exists());
}

/// Item 4: inside brackets, names and numbers behave alike: `[k (1 - k); 0 1]` is 2×2, as
/// `[2 (1 - k); 0 1]` is, while outside brackets `k (1 - k)` stays a product.
#[test]
fn names_and_numbers_alike_inside_brackets() {
    let a_of = |dynamics: &str| {
        let p = model(&format!(
            "system s {{ state x1 in [0, 2], x2 in [0, 2]; const k = 0.25;
               mode m on {{ x1 <= 2 }} {{ {dynamics} }} }}"
        ));
        p.systems[0].modes[0].a().clone()
    };
    let juxt = a_of("x' = [k (1 - k); 0 1] x;");
    assert_eq!(juxt.as_slice(), a_of("x' = [0.25 0.75; 0 1] x;").as_slice());
    let number = a_of("x' = [2 (1 - k); 0 1] x;");
    assert_eq!(number.as_slice(), a_of("x' = [2 0.75; 0 1] x;").as_slice());
    // A function keeps its argument, and a product outside brackets is still one.
    let f = a_of("x' = [sqrt(k) 0; 0 1] x;");
    assert_eq!(f.as_slice(), a_of("x' = [0.5 0; 0 1] x;").as_slice());
    let product = a_of("x1' = k (1 - k) x1; x2' = x2;");
    assert_eq!(
        product.as_slice(),
        a_of("x' = [0.1875 0; 0 1] x;").as_slice()
    );
}

/// Item 10: a controller with many ranks (70 cells in a line, rank 0 to 69) gets one colour
/// bar in its picture's legend, not 70 swatches cut off at the bottom.
#[test]
fn many_ranks_get_a_colour_bar() {
    let (p, abs) = built(&many_regions(70, "F r69", false));
    let sys = &p.systems[0];
    let (c, _) = synthesize_spec(sys, &abs, &p.specs[0], Semantics::Game, None).expect("solves");
    let svg = pwac::emit::svg::controller_svg(sys, &abs, &c)
        .expect("draws")
        .expect("a 1-D picture");
    assert!(svg.contains("fill=\"url(#ranks)\""), "a colour bar");
    assert!(svg.contains(">wins, rank 0<") && svg.contains(">rank 69<"));
    assert!(!svg.contains(">wins, rank 1<"), "no swatch per rank");
}

/// Item 11: the README's sample of `pwac simulate` is what pwac prints today, and its list of
/// benchmarks names every bench of `benches/`.
#[test]
fn the_readme_shows_what_pwac_prints() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let cmd = "$ pwac simulate examples/pola2013.pwa --from '-2.9, 0.2'\n";
    let start = readme.find(cmd).expect("the sample") + cmd.len();
    let sample = &readme[start..start + readme[start..].find("```").unwrap()];
    let o = Command::new(env!("CARGO_BIN_EXE_pwac"))
        .current_dir(&root)
        .args(["simulate", "examples/pola2013.pwa", "--from", "-2.9, 0.2"])
        .output()
        .expect("pwac runs");
    assert_eq!(String::from_utf8_lossy(&o.stdout), sample);
    let benches = readme
        .lines()
        .find(|l| l.contains("cargo bench --bench"))
        .expect("the bench list");
    for e in std::fs::read_dir(root.join("benches")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if let Some(bench) = name.strip_suffix(".rs") {
            assert!(benches.contains(bench), "`{bench}` missing from {benches}");
        }
    }
}
