//! Issue 21's tasks (benches/data/nd/): spec-guided refinement beside a uniform box grid,
//! SCOTS-style, in the same run. Each case runs in a child process of this bench, so that its
//! peak RSS (VmHWM) is its own. Printed per case: coverage, share of the exact limit (where
//! the file derives one), cells, transitions, seconds and peak RSS; for the refinement also
//! its seconds per phase (abstraction, classes, game; `refine::PhaseSeconds`).
//!
//! The grid: box cells of a uniform grid of X's box, inputs the points of a uniform grid of
//! U's box; a cell's image under an input point is over-approximated by interval arithmetic
//! (`A c + B u + E w_c + f ± (|A| r + |E| w_r)`, the growth bound of a linear map), per mode
//! whose domain meets the cell in volume; its successors are the grid cells that image box
//! meets, an input whose image leaves X is not allowed, a cell meeting the avoided region
//! (with positive volume) loses, a cell inside the goal wins at once. This is the abstraction
//! of SCOTS v0.2 for affine dynamics.
//!
//! `cargo bench --bench nd_tasks` runs every case; `-- NAME` one of them;
//! `PWAC_BENCH_SECONDS` bounds each refinement (60 s by default).
#![forbid(unsafe_code)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "a bench stops on a broken fixture by panicking"
)]

use pwac::model::{Program, RefineOperator, Semantics, SpecBody, System};
use pwac::polytope::Polytope;
use pwac::refine::{default_grid, patience_for, refine, RefineOptions, Task};
use std::time::Instant;

mod support;

/// One task: its file, spec, the regions the grid avoids and reaches, the grids to try
/// (cells per axis), the input points per axis, the exact limit (fraction of X) when the
/// file derives it, and coverages published for it elsewhere (a label without spaces, `_`
/// for one, and the fraction of X), which the refinement's rounds are measured against as
/// against the grids'.
struct Case {
    name: &'static str,
    file: &'static str,
    spec: &'static str,
    avoid: Option<&'static str>,
    goal: &'static str,
    grids: &'static [&'static [usize]],
    inputs: usize,
    limit: Option<f64>,
    published: &'static [(&'static str, f64)],
}

const CASES: &[Case] = &[
    Case {
        name: "plates3d",
        file: "benches/data/nd/plates3d.pwa",
        spec: "reach_dock",
        avoid: Some("wall"),
        goal: "goal",
        grids: &[
            &[8, 8, 8],
            &[12, 12, 12],
            &[13, 13, 13],
            &[14, 14, 14],
            &[15, 15, 15],
            &[16, 16, 16],
            &[24, 24, 24],
            &[40, 40, 40],
        ],
        inputs: 5,
        limit: Some(0.8125),
        published: &[],
    },
    Case {
        name: "mpt_pwa3d_w",
        file: "benches/data/nd/mpt_pwa3d_w.pwa",
        spec: "home",
        avoid: None,
        goal: "goal",
        grids: &[&[20, 12, 20], &[40, 24, 40]],
        inputs: 11,
        limit: None,
        // Issue 21: SCOTS v0.2 on this system, 38,400 cells in 0.30 s.
        published: &[("SCOTS_v0.2_(issue_21)", 0.0227)],
    },
    Case {
        name: "carts4d",
        file: "benches/data/nd/carts4d.pwa",
        spec: "rest",
        avoid: None,
        goal: "goal",
        grids: &[&[10, 10, 10, 10], &[15, 15, 15, 15]],
        inputs: 5,
        limit: None,
        published: &[],
    },
    Case {
        name: "door2d",
        file: "benches/data/nd/door2d.pwa",
        spec: "through",
        avoid: Some("wall"),
        goal: "goal",
        grids: &[&[80, 80], &[160, 160], &[320, 320]],
        inputs: 9,
        limit: Some(0.759375),
        published: &[],
    },
    Case {
        name: "wall2d",
        file: "benches/data/nd/wall2d.pwa",
        spec: "around",
        avoid: Some("wall"),
        goal: "goal",
        grids: &[&[24, 24], &[48, 48], &[96, 96]],
        inputs: 9,
        limit: Some(32.0 / 36.0),
        published: &[],
    },
];

fn program(path: &str) -> Program {
    let src = std::fs::read_to_string(path).expect("the fixture exists");
    pwac::lower::compile_str(path, &src).expect("compiles")
}

/// The peak resident set of this process, in MiB.
fn peak_mb() -> f64 {
    support::peak_bytes() / (1024.0 * 1024.0)
}

fn limit_share(c: &Case, cov: f64) -> String {
    c.limit
        .map_or("-".into(), |l| format!("{:.1} %", 100.0 * cov / l))
}

/// The refinement of one case, as a compile with the file's settings would run it (the
/// default grid when the file has none). `grids`: each grid's label and coverage, measured
/// in this run; per grid, the first round whose controller covers as much is printed (its
/// cells and the rounds' seconds up to it), or that no round did.
fn run_refine(c: &Case, seconds: f64, grids: &[(String, f64)]) {
    let p = program(c.file);
    let sys = &p.systems[0];
    let spec = p.specs.iter().find(|s| s.name == c.spec).expect("spec");
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    let semantics = match spec.body {
        SpecBody::Runs(_) => Semantics::Paper,
        SpecBody::Ltl(_) => Semantics::Game,
    };
    let tasks = vec![Task {
        spec,
        semantics,
        grid: sys
            .controller
            .inputs_grid
            .or_else(|| default_grid(sys.u.dim())),
        dfa: pwac::synthesis::spec_dfa(&spec.body, &props).expect("DFA"),
    }];
    let opts = RefineOptions {
        operator: RefineOperator::Split,
        split: sys.abstraction.split,
        max_seconds: seconds,
        target_coverage: sys.abstraction.target_coverage.map_or(1.0, |t| t / 100.0),
        patience: patience_for(sys.x.dim()),
        ..RefineOptions::default()
    };
    let t = Instant::now();
    let r = refine(sys, &tasks, &opts).expect("refinement");
    let secs = t.elapsed().as_secs_f64();
    let cov = r.controllers[0].coverage;
    // The joining's row, when it removed cells: the cells before it and its seconds.
    let rounds = r.abstraction.rounds.as_slice();
    let joined = match rounds {
        [.., before, last] if last.joined > 0 => format!(
            "; joined {} of {} cells in {:.2} s",
            last.joined, before.states, last.seconds
        ),
        _ => String::new(),
    };
    let p = r.phases;
    println!(
        "{:<12} {:<22} {:>8.2} % {:>8} {:>9} {:>11} {:>8.2} {:>8.0}   ({}{joined}; abstraction {:.2} s, classes {:.2} s, game {:.2} s)",
        c.name,
        "refined",
        100.0 * cov,
        limit_share(c, cov),
        r.abstraction.cells.len(),
        r.abstraction.transitions.len(),
        secs,
        peak_mb(),
        r.stop.text(),
        p.abstraction,
        p.classes,
        p.game
    );
    for (label, g) in grids {
        let mut secs = 0.0;
        let hit = rounds.iter().find_map(|s| {
            secs += s.seconds;
            let cov = s.coverage.first().map_or(0.0, |(_, v)| *v);
            (cov >= *g).then_some((s.round, s.states, secs, cov))
        });
        match hit {
            Some((round, states, secs, cov)) => println!(
                "{:<12}   reaches {}'s {:.2} % in round {round}: {:.2} % with {states} states after {secs:.2} s of rounds",
                c.name,
                reference(label),
                100.0 * g,
                100.0 * cov
            ),
            None => println!(
                "{:<12}   never reaches {}'s {:.2} %",
                c.name,
                reference(label),
                100.0 * g
            ),
        }
    }
}

/// How a coverage the rounds are measured against is named: a grid of this run by its cells
/// per axis, a published one by its label.
fn reference(label: &str) -> String {
    if label.starts_with(|c: char| c.is_ascii_digit()) {
        format!("grid {label}")
    } else {
        label.replace('_', " ")
    }
}

/// The grid baseline of one case at `n` cells per axis.
fn run_grid(c: &Case, n: &[usize]) {
    let p = program(c.file);
    let sys = &p.systems[0];
    let t = Instant::now();
    let (cov, cells, trans) = box_grid(sys, c, n);
    let secs = t.elapsed().as_secs_f64();
    let label = format!(
        "grid {}",
        n.iter()
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join("x")
    );
    println!(
        "{:<12} {:<22} {:>8.2} % {:>8} {:>9} {:>11} {:>8.2} {:>8.0}",
        c.name,
        &label,
        100.0 * cov,
        limit_share(c, cov),
        cells,
        trans,
        secs,
        peak_mb()
    );
    // For the parent, which tells the refinement what each grid covered.
    println!(
        "{GRID_COVERAGE} {} {cov}",
        label.trim_start_matches("grid ")
    );
}

/// The prefix of a grid child's last line: its label and coverage, read by the parent.
const GRID_COVERAGE: &str = "=grid";

/// `(lo, hi)` of a polytope's box.
fn bbox(p: &Polytope) -> (Vec<f64>, Vec<f64>) {
    let b = p.bounding_box().expect("bounded");
    (
        b.lo.iter().copied().collect(),
        b.hi.iter().copied().collect(),
    )
}

fn meets_volume(p: &Polytope, lo: &[f64], hi: &[f64]) -> bool {
    let b = Polytope::from_box(lo, hi).expect("box");
    b.intersect(p)
        .and_then(|q| q.is_full_dim())
        .unwrap_or(false)
}

fn inside(p: &Polytope, lo: &[f64], hi: &[f64]) -> bool {
    let n = lo.len();
    (0..1usize << n).all(|mask| {
        let x: Vec<f64> = (0..n)
            .map(|i| if mask >> i & 1 == 1 { hi[i] } else { lo[i] })
            .collect();
        (0..p.n_rows()).all(|r| {
            let ax: f64 = (0..n).map(|j| p.a()[(r, j)] * x[j]).sum();
            ax <= p.b()[r] + 1e-9
        })
    })
}

/// A uniform box-grid abstraction of the case, solved for reach-avoid (see the module docs):
/// `(winning share of X, cells, transitions)`.
fn box_grid(sys: &System, c: &Case, n: &[usize]) -> (f64, usize, usize) {
    let dim = n.len();
    let (xlo, xhi) = bbox(&sys.x);
    let h: Vec<f64> = (0..dim).map(|i| (xhi[i] - xlo[i]) / n[i] as f64).collect();
    let total: usize = n.iter().product();
    let region = |name: &str| {
        sys.regions
            .iter()
            .find(|r| r.name == name)
            .expect("region")
            .pieces
            .clone()
    };
    let goal = region(c.goal);
    let avoid = c.avoid.map(region).unwrap_or_default();
    let (ulo, uhi) = bbox(&sys.u);
    let m = ulo.len();
    let k = c.inputs;
    let inputs: Vec<Vec<f64>> = (0..k.pow(m as u32))
        .map(|mut idx| {
            (0..m)
                .map(|a| {
                    let i = idx % k;
                    idx /= k;
                    ulo[a] + (uhi[a] - ulo[a]) * i as f64 / (k - 1) as f64
                })
                .collect()
        })
        .collect();
    let (wc, wr) = match &sys.disturbance {
        Some(d) => {
            let (l, u) = bbox(&d.w);
            (
                l.iter().zip(&u).map(|(a, b)| 0.5 * (a + b)).collect(),
                l.iter().zip(&u).map(|(a, b)| 0.5 * (b - a)).collect(),
            )
        }
        None => (Vec::new(), Vec::new()),
    };
    let cell_box = |mut idx: usize| {
        let mut lo = vec![0.0; dim];
        let mut hi = vec![0.0; dim];
        for a in 0..dim {
            let i = idx % n[a];
            idx /= n[a];
            lo[a] = xlo[a] + h[a] * i as f64;
            hi[a] = lo[a] + h[a];
        }
        (lo, hi)
    };
    // Per cell and input: the index box of its successors, or None (leaves X).
    type Succ = Option<(Vec<usize>, Vec<usize>)>;
    let mut succ: Vec<Vec<Succ>> = Vec::with_capacity(total);
    let mut bad = vec![false; total];
    let mut win = vec![false; total];
    let mut trans = 0usize;
    for cell in 0..total {
        let (lo, hi) = cell_box(cell);
        bad[cell] = avoid.iter().any(|p| meets_volume(p, &lo, &hi));
        win[cell] = !bad[cell] && goal.iter().any(|p| inside(p, &lo, &hi));
        let modes: Vec<usize> = (0..sys.modes.len())
            .filter(|&i| meets_volume(&sys.modes[i].domain, &lo, &hi))
            .collect();
        let ctr: Vec<f64> = lo.iter().zip(&hi).map(|(a, b)| 0.5 * (a + b)).collect();
        let rad: Vec<f64> = lo.iter().zip(&hi).map(|(a, b)| 0.5 * (b - a)).collect();
        let mut row = Vec::with_capacity(inputs.len());
        for u in &inputs {
            let (mut ilo, mut ihi) = (vec![f64::INFINITY; dim], vec![f64::NEG_INFINITY; dim]);
            for &md in &modes {
                let map = &sys.modes[md].map;
                let e = sys.e(md);
                for i in 0..dim {
                    let mut y = map.f[i];
                    let mut r = 0.0;
                    for j in 0..dim {
                        y += map.a[(i, j)] * ctr[j];
                        r += map.a[(i, j)].abs() * rad[j];
                    }
                    for (j, uj) in u.iter().enumerate() {
                        y += map.b[(i, j)] * uj;
                    }
                    if let Some(e) = e {
                        for j in 0..wc.len() {
                            y += e[(i, j)] * wc[j];
                            r += e[(i, j)].abs() * wr[j];
                        }
                    }
                    ilo[i] = ilo[i].min(y - r);
                    ihi[i] = ihi[i].max(y + r);
                }
            }
            let leaves = modes.is_empty()
                || (0..dim).any(|i| ilo[i] < xlo[i] - 1e-12 || ihi[i] > xhi[i] + 1e-12);
            row.push(if leaves {
                None
            } else {
                let a: Vec<usize> = (0..dim)
                    .map(|i| (((ilo[i] - xlo[i]) / h[i] + 1e-9).floor() as usize).min(n[i] - 1))
                    .collect();
                let b: Vec<usize> = (0..dim)
                    .map(|i| {
                        (((ihi[i] - xlo[i]) / h[i] - 1e-9).ceil() as usize)
                            .saturating_sub(1)
                            .min(n[i] - 1)
                            .max(a[i])
                    })
                    .collect();
                trans += (0..dim).map(|i| b[i] - a[i] + 1).product::<usize>();
                Some((a, b))
            });
        }
        succ.push(row);
    }
    let strides: Vec<usize> = (0..dim)
        .scan(1usize, |s, i| {
            let v = *s;
            *s *= n[i];
            Some(v)
        })
        .collect();
    let all_win = |(a, b): &(Vec<usize>, Vec<usize>), win: &[bool]| {
        let mut idx = a.clone();
        loop {
            let flat: usize = (0..dim).map(|i| idx[i] * strides[i]).sum();
            if !win[flat] {
                return false;
            }
            let mut i = 0;
            loop {
                if i == dim {
                    return true;
                }
                idx[i] += 1;
                if idx[i] <= b[i] {
                    break;
                }
                idx[i] = a[i];
                i += 1;
            }
        }
    };
    loop {
        let mut grew = false;
        for cell in 0..total {
            if win[cell] || bad[cell] {
                continue;
            }
            if succ[cell].iter().flatten().any(|s| all_win(s, &win)) {
                win[cell] = true;
                grew = true;
            }
        }
        if !grew {
            break;
        }
    }
    let x_vol: f64 = (0..dim).map(|i| xhi[i] - xlo[i]).product();
    let cell_vol: f64 = h.iter().product();
    let won = win.iter().filter(|&&w| w).count();
    (won as f64 * cell_vol / x_vol, total, trans)
}

/// Runs this bench as a child on one case: its stdout, or a line saying how it failed.
fn child(me: &std::path::Path, name: &str, args: &[String]) -> String {
    let out = std::process::Command::new(me)
        .arg("--case")
        .arg(name)
        .args(args)
        .output()
        .expect("the child runs");
    let mut text = String::from_utf8_lossy(&out.stdout).into_owned();
    if !out.status.success() {
        text.push_str(&format!(
            "{:<12} {:<22} failed: {}\n",
            name,
            args.join(" "),
            String::from_utf8_lossy(&out.stderr)
                .lines()
                .last()
                .unwrap_or("")
        ));
    }
    text
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seconds: f64 = std::env::var("PWAC_BENCH_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60.0);
    // A child: `--case NAME refine [LABEL COVERAGE]...` or `--case NAME grid I`.
    if let Some(i) = args.iter().position(|a| a == "--case") {
        let c = CASES
            .iter()
            .find(|c| c.name == args[i + 1])
            .expect("a case");
        match args[i + 2].as_str() {
            "refine" => {
                let grids: Vec<(String, f64)> = args[i + 3..]
                    .chunks(2)
                    .map(|p| (p[0].clone(), p[1].parse().expect("a coverage")))
                    .collect();
                run_refine(c, seconds, &grids)
            }
            _ => run_grid(
                c,
                c.grids[args[i + 3].parse::<usize>().expect("grid index")],
            ),
        }
        return;
    }
    let only: Vec<&String> = args.iter().filter(|a| !a.starts_with('-')).collect();
    println!(
        "{:<12} {:<22} {:>10} {:>8} {:>9} {:>11} {:>8} {:>8}",
        "task", "method", "coverage", "% limit", "cells", "transitions", "seconds", "peak MB"
    );
    let me = std::env::current_exe().expect("the bench binary");
    for c in CASES {
        if !only.is_empty() && !only.iter().any(|o| *o == c.name) {
            continue;
        }
        // The grids first, so that the refinement is told what each covered; printed after it.
        let mut rows = String::new();
        let mut grids: Vec<String> = Vec::new();
        for g in 0..c.grids.len() {
            let out = child(&me, c.name, &["grid".into(), g.to_string()]);
            for line in out.lines() {
                match line.strip_prefix(GRID_COVERAGE) {
                    Some(rest) => grids.extend(rest.split_whitespace().map(String::from)),
                    None => {
                        rows.push_str(line);
                        rows.push('\n');
                    }
                }
            }
        }
        let mut refine_args = vec!["refine".to_string()];
        refine_args.extend(grids);
        for (label, cov) in c.published {
            refine_args.extend([label.to_string(), cov.to_string()]);
        }
        print!("{}", child(&me, c.name, &refine_args));
        print!("{rows}");
    }
}
