//! Continuous-time modes and controlled switching (docs/semantics.md, "Continuous time",
//! "Controlled switching"), on the DC-DC boost converter of examples/dcdc.pwa:
//!
//! - the exact zero-order hold of `lower::sample` against a classical Runge-Kutta
//!   integration written here, for random matrices (singular ones included) and for the
//!   converter's two modes, whose continuous form is typed here from SCOTS's parameters;
//! - the switched abstraction: every cell has one mode per value, and the image of every
//!   sampled point of a cell under every value lands in a successor of the cell under that
//!   value (or the cell has exits under it, when the image leaves X);
//! - the closed loop of `G safe`: 1,000 runs from random winning states, no safety violation;
//! - the refined cover of `G safe` (docs/semantics.md, "Refinement of specs that hold
//!   forever"): the 100 × 100 grid's share of the band with a fifth of its cells at most, the winning
//!   share checked by sampling, 1,000 closed-loop runs whose every step is an independent
//!   Runge-Kutta integration of the chosen mode's ODE, and `pwac simulate --controller`
//!   replaying the controller file `pwac compile --refine` writes.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use nalgebra::{DMatrix, DVector};
use pwac::lower::sample::zero_order_hold;
use pwac::model::{Continuous, Program, Semantics};

/// Steps of the Runge-Kutta integration over one period.
const RK4_STEPS: usize = 2000;

/// Largest entrywise difference allowed between the exponential and the integration (RK4's
/// error at `RK4_STEPS` steps over a period is far below it for the matrices here).
const RK4_TOL: f64 = 1e-9;

use crate::sampling_support;
use sampling_support::{sample_in, XorShift as Rng};

/// Uniform in `[lo, hi)`.
fn uniform(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.next_f64()
}

/// `x(tau)` of `dx/dt = A x + g` (g constant) from `x0`, by classical RK4.
fn rk4(a: &DMatrix<f64>, g: &DVector<f64>, x0: &DVector<f64>, tau: f64) -> DVector<f64> {
    rk4_steps(a, g, x0, tau, RK4_STEPS)
}

/// [`rk4`] with `steps` steps over the period.
fn rk4_steps(
    a: &DMatrix<f64>,
    g: &DVector<f64>,
    x0: &DVector<f64>,
    tau: f64,
    steps: usize,
) -> DVector<f64> {
    let h = tau / steps as f64;
    let rhs = |x: &DVector<f64>| a * x + g;
    let mut x = x0.clone();
    for _ in 0..steps {
        let k1 = rhs(&x);
        let k2 = rhs(&(&x + &k1 * (h / 2.0)));
        let k3 = rhs(&(&x + &k2 * (h / 2.0)));
        let k4 = rhs(&(&x + &k3 * h));
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    x
}

/// The sampled `(A_d, B_d, f_d, E_d)` of `c` by integration: column i of `A_d` from `e_i`
/// with nothing applied, column j of `B_d` (`E_d`) from 0 with `u = e_j` (`w = e_j`), `f_d`
/// from 0 with the affine term alone.
type Sampled = (DMatrix<f64>, DMatrix<f64>, DVector<f64>, DMatrix<f64>);

fn integrated(c: &Continuous, tau: f64) -> Sampled {
    let n = c.a.nrows();
    let zero = DVector::zeros(n);
    let ad = DMatrix::from_fn(n, n, |r, i| {
        rk4(
            &c.a,
            &zero,
            &DVector::from_fn(n, |k, _| f64::from(k == i)),
            tau,
        )[r]
    });
    let col = |m: &DMatrix<f64>, j: usize| -> DVector<f64> { m.column(j).into_owned() };
    let bd = DMatrix::from_fn(n, c.b.ncols(), |r, j| {
        rk4(&c.a, &col(&c.b, j), &zero, tau)[r]
    });
    let ed = DMatrix::from_fn(n, c.e.ncols(), |r, j| {
        rk4(&c.a, &col(&c.e, j), &zero, tau)[r]
    });
    let fd = rk4(&c.a, &c.f, &zero, tau);
    (ad, bd, fd, ed)
}

fn max_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

fn assert_matches(c: &Continuous, tau: f64, what: &str) {
    let (a, b, f, e) = zero_order_hold(c, tau);
    let (ia, ib, ifd, ie) = integrated(c, tau);
    let fm = |v: &DVector<f64>| DMatrix::from_column_slice(v.len(), 1, v.as_slice());
    for (name, x, y) in [
        ("A_d", &a, &ia),
        ("B_d", &b, &ib),
        ("E_d", &e, &ie),
        ("f_d", &fm(&f), &fm(&ifd)),
    ] {
        let d = max_diff(x, y);
        assert!(d <= RK4_TOL, "{what}: {name} differs by {d:e}\n{x}\n{y}");
    }
}

fn random_matrix(rng: &mut Rng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| uniform(rng, -1.0, 1.0))
}

#[test]
fn zero_order_hold_matches_runge_kutta_on_random_and_singular_matrices() {
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    for case in 0..40 {
        let n = 1 + case % 3;
        let (m, q) = (case % 2 + 1, case % 3);
        let mut a = random_matrix(&mut rng, n, n);
        // Every fourth case singular: a zero column (an integrator), or a nilpotent block.
        match case % 4 {
            1 => a.column_mut(0).fill(0.0),
            3 if n >= 2 => {
                a.fill(0.0);
                a[(0, 1)] = 1.0;
            }
            3 => a.fill(0.0),
            _ => {}
        }
        if case % 4 == 1 || case % 4 == 3 {
            assert!(a.determinant().abs() < 1e-12, "case {case} is singular");
        }
        let c = Continuous {
            a,
            b: random_matrix(&mut rng, n, m),
            f: DVector::from_fn(n, |_, _| uniform(&mut rng, -1.0, 1.0)),
            e: random_matrix(&mut rng, n, q),
        };
        let tau = uniform(&mut rng, 0.05, 1.5);
        assert_matches(
            &c,
            tau,
            &format!("random case {case} (n = {n}, tau = {tau})"),
        );
    }
}

fn dcdc() -> Program {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/dcdc.pwa");
    pwac::lower::compile_file(&path).expect("compiles").0
}

/// The converter's modes as SCOTS writes them (parameters typed here, not read from the
/// file), lowered by the file through the front end, equal the integration of the ODE.
#[test]
fn the_converter_is_lowered_as_its_ode_integrates() {
    let (xc, xl, rc, rl, ro, vs) = (70.0, 3.0, 0.005, 0.05, 1.0, 1.0);
    let on = DMatrix::from_row_slice(2, 2, &[-rl / xl, 0.0, 0.0, -1.0 / (xc * (ro + rc))]);
    let off = DMatrix::from_row_slice(
        2,
        2,
        &[
            -(1.0 / xl) * (rl + ro * rc / (ro + rc)),
            -(1.0 / xl) * ro / (5.0 * (ro + rc)),
            (1.0 / xc) * 5.0 * ro / (ro + rc),
            -(1.0 / xc) * (1.0 / (ro + rc)),
        ],
    );
    let prog = dcdc();
    let sys = &prog.systems[0];
    assert_eq!(sys.sample.as_ref().map(|s| s.tau), Some(0.5));
    for (mode, a) in sys.modes.iter().zip([on, off]) {
        let c = Continuous {
            a,
            b: DMatrix::zeros(2, 0),
            f: DVector::from_row_slice(&[vs / xl, 0.0]),
            e: DMatrix::zeros(2, 0),
        };
        assert_eq!(mode.continuous.as_ref().map(|k| &k.a), Some(&c.a));
        let (ia, _, ifd, _) = integrated(&c, 0.5);
        let d = max_diff(&mode.map.a, &ia).max(
            (&mode.map.f - &ifd)
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs())),
        );
        assert!(d <= RK4_TOL, "mode {}: {d:e}", mode.name);
    }
}

/// The DC-DC model with X_0 cut into an `n × n` grid by half-plane regions (as
/// tests/omega/patrol.pwa does): the uniform A_M of the file stays unrealizable at the orders
/// it can build (docs/semantics.md), so the closed loop runs on this cover.
fn gridded(n: usize) -> Program {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/dcdc.pwa");
    let src = std::fs::read_to_string(&path).expect("the example");
    let mut cuts = String::new();
    for i in 1..n {
        let t = i as f64 / n as f64;
        cuts += &format!("    region gx{i} = {{ x1 <= {} }};\n", 1.15 + 0.4 * t);
        cuts += &format!("    region gy{i} = {{ x2 <= {} }};\n", 5.45 + 0.4 * t);
    }
    let src = src
        .replace("    region safe =", &format!("{cuts}    region safe ="))
        .replace(
            "abstraction for dcdc { order 2; }",
            "abstraction for dcdc { order 0; }",
        );
    assert!(
        src.contains("order 0;"),
        "the example's abstraction block moved"
    );
    pwac::lower::compile_str("dcdc_grid.pwa", &src).expect("compiles")
}

#[test]
fn switched_transitions_agree_with_sampled_points() {
    let prog = dcdc();
    let sys = &prog.systems[0];
    let abs =
        pwac::abstraction::build(sys, &pwac::abstraction::BuildOptions::order(2)).expect("A_2");
    let mut rng = Rng(0x5DEE_CE66_D1CE_4E5B);
    let locate = |x: &[f64]| pwac::synthesis::closed_loop::cells_containing(&abs, x);
    let mut checked = 0;
    for cell in &abs.cells {
        assert_eq!(cell.choices.len(), 2, "{}: one mode per value", cell.name);
        for _ in 0..20 {
            let x = sample_in(&cell.poly, &mut rng);
            for (v, ch) in cell.choices.iter().enumerate() {
                let md = &sys.modes[ch.mode];
                assert_eq!(
                    md.when,
                    Some(v),
                    "{}: value {v} has its own mode",
                    cell.name
                );
                let y = &md.map.a * DVector::from_row_slice(&x) + &md.map.f;
                let inside = pwac::synthesis::closed_loop::in_x(sys, y.as_slice());
                let hits = locate(y.as_slice());
                let to: Vec<usize> = abs
                    .transitions
                    .iter()
                    .filter(|t| t.from == cell.id && t.value() == Some(v))
                    .map(|t| t.to)
                    .collect();
                if inside {
                    // In a successor cell, or (in X but in no cell) in the remainder.
                    let ok = if hits.is_empty() {
                        abs.remainder.is_some_and(|r| to.contains(&r))
                    } else {
                        hits.iter().any(|k| to.contains(k))
                    };
                    assert!(
                        ok,
                        "{}: the image under value {v} is in no successor",
                        cell.name
                    );
                } else {
                    assert!(!ch.exits.is_empty(), "{}: value {v} leaves X", cell.name);
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 1000, "{checked}");
}

/// 1,000 closed-loop runs of 100 steps from random states of the band in the controller's
/// winning region, each trace handed to `check`.
fn from_winning_states(
    sys: &pwac::model::System,
    spec: &pwac::model::Spec,
    replay: &pwac::simulate::Replay,
    rng: &mut Rng,
    mut check: impl FnMut(&pwac::simulate::Trace),
) {
    let mut runs = 0;
    while runs < 1000 {
        let x0 = [uniform(rng, 1.15, 1.55), uniform(rng, 5.45, 5.85)];
        if replay.locate(&x0, None).is_none() {
            continue;
        }
        let opts = pwac::simulate::SimOptions {
            steps: 100,
            disturbance: None,
        };
        let t = pwac::simulate::closed_loop(sys, spec, replay, &x0, &opts).expect("starts");
        runs += 1;
        check(&t);
    }
}

#[test]
fn the_gridded_converter_stays_safe_in_1000_closed_loop_runs() {
    use pwac::pipeline;
    use pwac::simulate::Replay;
    let prog = gridded(100);
    let sys = &prog.systems[0];
    let spec = &prog.specs[0];
    let abs =
        pwac::abstraction::build(sys, &pwac::abstraction::BuildOptions::order(0)).expect("A_0");
    assert_eq!(abs.cells.len(), 100 * 100);
    let (c, _) =
        pipeline::synthesize_spec(sys, &abs, spec, Semantics::Game, None).expect("the game");
    assert!(c.realizable);
    // The box grid of benches/dcdc.rs at 100 × 100 keeps 8578 boxes: the exact images meet
    // the same boxes here.
    let winning = c.initial_rank.iter().filter(|r| r.is_some()).count();
    assert!(winning > 8000, "{winning} winning cells");
    let replay = Replay::from_controller(sys, &abs, &c).expect("replays");
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut violations, mut both) = (0, [false; 2]);
    from_winning_states(sys, spec, &replay, &mut rng, |t| {
        let watch = t.watch.as_ref().expect("a safety spec is watched");
        violations += usize::from(watch.violation.is_some() || !t.end.succeeded());
        assert_eq!(t.steps.len(), 101);
        for s in &t.steps {
            if let Some(m) = s.mode {
                both[m] = true;
            }
        }
    });
    assert_eq!(violations, 0);
    assert!(both[0] && both[1], "the controller switches: {both:?}");
}

/// The share of the band the 100 × 100 box grid of benches/dcdc.rs keeps (85.78 %).
const GRID_SHARE: f64 = 0.8578;

/// Runge-Kutta steps per period in the closed-loop check (its error is below 1e-12 here).
const LOOP_RK4_STEPS: usize = 40;

/// Largest distance allowed between the replay's next state and the integration's.
const LOOP_TOL: f64 = 1e-9;

/// Refines `G safe` on the converter until its invariant set reaches the grid's share.
fn refined_dcdc(prog: &Program) -> pwac::refine::Refined {
    let sys = &prog.systems[0];
    let specs: Vec<&pwac::model::Spec> = prog.specs.iter().collect();
    let o = pwac::pipeline::Overrides::default();
    let tasks = pwac::pipeline::refine_tasks(&o, sys, &specs).expect("tasks");
    let opts = pwac::refine::RefineOptions {
        target_coverage: GRID_SHARE,
        max_seconds: 50.0,
        ..Default::default()
    };
    pwac::refine::refine(sys, &tasks, &opts).expect("refines")
}

#[test]
fn the_refined_converter_reaches_the_grids_share_and_stays_safe_under_the_ode() {
    use pwac::simulate::Replay;
    let prog = dcdc();
    let sys = &prog.systems[0];
    let spec = &prog.specs[0];
    let out = refined_dcdc(&prog);
    let c = &out.controllers[0];
    let abs = &out.abstraction;
    assert!(c.realizable);
    assert!(c.coverage >= GRID_SHARE, "{}", c.coverage);
    // At least 5 times fewer cells than the grid's 10,000 (measured: 187, after joining the
    // pieces back; docs/semantics.md, "Joining pieces back").
    assert!(abs.cells.len() * 5 <= 10_000, "{} cells", abs.cells.len());
    let last = abs.rounds.last().expect("rounds");
    assert!(last.joined > 0, "the last round joins pieces back");
    assert!(abs.cells.iter().all(|c| c.choices.len() == 2));
    let replay = Replay::from_controller(sys, abs, c).expect("replays");
    // The winning share by sampling the band: points in a winning cell.
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    let n = 20_000;
    let won = (0..n)
        .filter(|_| {
            let x = [uniform(&mut rng, 1.15, 1.55), uniform(&mut rng, 5.45, 5.85)];
            replay.locate(&x, None).is_some()
        })
        .count();
    let share = won as f64 / n as f64;
    assert!(
        (share - c.coverage).abs() < 0.01,
        "{share} against {}",
        c.coverage
    );
    let mut both = [false; 2];
    from_winning_states(sys, spec, &replay, &mut rng, |t| {
        let watch = t.watch.as_ref().expect("a safety spec is watched");
        assert!(
            watch.violation.is_none() && t.end.succeeded(),
            "{:?}",
            t.steps[0].x
        );
        assert_eq!(t.steps.len(), 101);
        for w in t.steps.windows(2) {
            let m = w[0].mode.expect("the controller acts at every step");
            both[m] = true;
            let ode = sys.modes[m].continuous.as_ref().expect("continuous time");
            let x = DVector::from_row_slice(&w[0].x);
            let y = rk4_steps(&ode.a, &ode.f, &x, 0.5, LOOP_RK4_STEPS);
            let d = (y - DVector::from_row_slice(&w[1].x)).amax();
            assert!(d <= LOOP_TOL, "step from {:?}: {d:e}", w[0].x);
            assert!(pwac::synthesis::closed_loop::in_x(sys, &w[1].x));
        }
    });
    assert!(both[0] && both[1], "the controller switches: {both:?}");
}

#[test]
fn pwac_simulate_replays_the_refined_controller_file() {
    use std::process::Command;
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/dcdc.pwa");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("dcdc_refined");
    let _ = std::fs::remove_dir_all(&out);
    let compile = Command::new(env!("CARGO_BIN_EXE_pwac"))
        .arg("compile")
        .arg(&file)
        .args([
            "--refine",
            "--target-coverage",
            "85.78",
            "--emit",
            "json",
            "--out-dir",
        ])
        .arg(&out)
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&compile.stdout);
    assert!(compile.status.success(), "{text}");
    assert!(
        text.contains("every controller reached the target coverage"),
        "{text}"
    );
    let controller = std::fs::read_dir(&out)
        .expect("the out dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.to_string_lossy().ends_with("controller.json"))
        .expect("a controller file");
    let sim = Command::new(env!("CARGO_BIN_EXE_pwac"))
        .arg("simulate")
        .arg(&file)
        .args(["--from", "1.35,5.65", "--steps", "200", "--controller"])
        .arg(&controller)
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&sim.stdout);
    assert!(
        sim.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    assert!(text.contains("safety part: no violation"), "{text}");
    assert!(
        text.contains("200 step(s), each in the game's winning region"),
        "{text}"
    );
}
