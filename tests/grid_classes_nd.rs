//! The input classes of an input grid outside the planar path (n ≥ 3, or a singular A) against
//! their definition: grid cell G of cell X^j has the transition `j → k` exactly when
//! `X^j ∩ {x : ∃u ∈ G, A x + B u + f ∈ X^k}` is full-dimensional. The classes decide most
//! cases in u-space, from `G ∩ V` (V the transition's input set) and, for one input, at the single
//! input where G touches V; here every (cell, grid cell, transition) is decided by the exact
//! projection `pre_within` of the definition instead, and both must agree; so must the
//! projection-free `pre_within_full_dim` the classes fall back on. Systems: the n-D corpus
//! (`corpus_support::gen_nd`, n = 3 and 4, 1 to 3 inputs) at order 1, the 3-D example, and the 3-D
//! example with a disturbance (`benches/data/nd/mpt_pwa3d_w.pwa`).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::corpus_support;

use corpus_support::gen_nd;
use pwac::abstraction::{build, BuildOptions};
use pwac::model::System;
use pwac::polytope::{pre_within, pre_within_full_dim};
use pwac::synthesis::classes::{
    classes, grid_classes_with, input_grid, lift_map, outgoing, ClassChoice,
};

/// Grid cells per input axis.
const GRID: usize = 4;
/// Triples checked per system at most (every k-th, k fixed per system), for the time of the
/// exact projections.
const PER_SYSTEM: usize = 600;

/// (cell, grid cell, transition) triples compared, those the definition's exact projection
/// could not decide (a solver failure), and the disagreements, on one system.
fn compare(sys: &System, order: usize) -> Option<(usize, usize, Vec<String>)> {
    let mut o = BuildOptions::order(order);
    o.split = sys.abstraction.split;
    o.max_states = 300;
    o.max_transitions = 3_000;
    let abs = build(sys, &o).ok()?;
    let t = std::time::Instant::now();
    let cls = classes(sys, &abs, ClassChoice::Grid(GRID)).expect("classes");
    eprintln!(
        "CLASSES {} {:?} cells {} transitions {}",
        sys.name,
        t.elapsed(),
        abs.cells.len(),
        abs.transitions.len()
    );
    let out = outgoing(&abs);
    let all: usize = abs
        .cells
        .iter()
        .zip(&cls)
        .map(|(c, cs)| cs.len() * out[c.id].len())
        .sum();
    let step = all.div_ceil(PER_SYSTEM).max(1);
    let (mut n, mut seen, mut failed, mut bad) = (0, 0, 0, Vec::new());
    for (cell, cs) in abs.cells.iter().zip(&cls) {
        // A disturbance is an extra input of the definition: `G × W` against `[B E]`.
        let map = match sys.e(cell.mode) {
            Some(e) => lift_map(&sys.modes[cell.mode].map, e),
            None => sys.modes[cell.mode].map.clone(),
        };
        let map = &map;
        for c in cs {
            let g = &match &sys.disturbance {
                Some(d) => pwac::model::product(&c.inputs[0], &d.w).expect("G × W"),
                None => (*c.inputs[0]).clone(),
            };
            for &t in &out[cell.id] {
                let tr = &abs.transitions[t];
                seen += 1;
                if seen % step != 0 {
                    continue;
                }
                let Some(target) = abs.cells.get(tr.to) else {
                    continue; // the remainder has no geometry
                };
                let Ok(want) =
                    pre_within(&cell.poly, map, g, &target.poly).and_then(|p| p.is_full_dim())
                else {
                    failed += 1;
                    continue;
                };
                let got = c.successors.contains(&tr.to);
                n += 1;
                // The projection-free test of the x-space fallback, against the projection.
                if let Ok(quick) = pre_within_full_dim(&cell.poly, map, g, &target.poly) {
                    if quick != want {
                        bad.push(format!(
                            "{}: {} -> {}: pre_within_full_dim {quick}, projection {want}",
                            sys.name,
                            abs.state_name(cell.id),
                            abs.state_name(tr.to)
                        ));
                    }
                }
                if want != got {
                    bad.push(format!(
                        "{}: {} -> {} with u in {:?}: classes {got}, definition {want}",
                        sys.name,
                        abs.state_name(cell.id),
                        abs.state_name(tr.to),
                        g.bounding_box().ok()
                    ));
                }
            }
        }
    }
    Some((n, failed, bad))
}

#[test]
fn nd_grid_classes_follow_their_definition() {
    let (mut systems, mut triples, mut failed, mut bad) = (0, 0, 0, Vec::new());
    for i in 0..48 {
        let g = gen_nd(i);
        if g.n > 4 || g.m == 0 {
            continue;
        }
        let Ok(p) = pwac::lower::compile_str(&g.name, &g.src) else {
            continue;
        };
        let sys = &p.systems[0];
        let t = std::time::Instant::now();
        let r = compare(sys, 1);
        eprintln!(
            "TIME {} n={} m={} {:?} {:?}",
            g.name,
            g.n,
            g.m,
            t.elapsed(),
            r.as_ref().map(|x| x.0)
        );
        if let Some((n, f, b)) = r {
            systems += 1;
            triples += n;
            failed += f;
            bad.extend(b);
        }
    }
    // The 3-D example, and the same system with a disturbance on every state.
    for file in ["examples/mpt_pwa3d.pwa", "benches/data/nd/mpt_pwa3d_w.pwa"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        let (p, _) = pwac::lower::compile_file(&path).expect("compiles");
        let (n, f, b) = compare(&p.systems[0], 1).expect("builds");
        systems += 1;
        triples += n;
        failed += f;
        bad.extend(b);
    }
    eprintln!(
        "{systems} systems: {triples} (cell, grid cell, transition) triples, {failed} the exact \
         projection could not decide, {} disagreements",
        bad.len()
    );
    assert!(failed * 50 <= triples, "{failed} undecided");
    assert!(bad.is_empty(), "{:#?}", &bad[..bad.len().min(5)]);
    assert!(systems >= 12, "only {systems} systems");
    assert!(triples >= 5_000, "only {triples} triples");
}

/// Axis-form systems (`corpus_support::gen_axis`), whose classes take the interval path
/// (`synthesis::box_classes`): the undisturbed ones against the definition's exact
/// projection ([`compare`]); the disturbed ones, whose exact projection (of `G × W`, 9-D)
/// is too slow here, class by class against the general vertex-and-LP path
/// (`grid_classes_with(.., false)`), which the test above checks against the definition.
#[test]
fn axis_aligned_grid_classes_follow_their_definition() {
    let (mut systems, mut triples, mut failed, mut bad) = (0, 0, 0, Vec::new());
    let (mut disturbed, mut classes_compared) = (0, 0);
    for i in 0..12u64 {
        let src = corpus_support::gen_axis(i);
        let p = pwac::lower::compile_str(&format!("ax{i}"), &src)
            .unwrap_or_else(|e| panic!("{src}\n{e:?}"));
        let sys = &p.systems[0];
        // The interval path must be the one that runs: the cells and input sets are boxes.
        let mut o = BuildOptions::order(1);
        o.split = sys.abstraction.split;
        let abs = build(sys, &o).expect("builds");
        assert!(
            abs.cells.iter().all(|c| c.poly.axis_box().is_some()),
            "ax{i}: a cell is not a box"
        );
        assert!(
            abs.transitions
                .iter()
                .all(|t| t.inputs.axis_box().is_some()),
            "ax{i}: an input set is not a box"
        );
        if sys.disturbance.is_some() {
            let out = outgoing(&abs);
            let grid = input_grid(&sys.u, GRID).expect("grid");
            for cell in &abs.cells {
                let fast = grid_classes_with(sys, &abs, cell, &out[cell.id], &grid, true)
                    .expect("interval path");
                let slow = grid_classes_with(sys, &abs, cell, &out[cell.id], &grid, false)
                    .expect("general path");
                for (a, b) in fast.iter().zip(&slow) {
                    assert_eq!(
                        (&a.successors, a.leaves),
                        (&b.successors, b.leaves),
                        "ax{i}: cell {}",
                        cell.name
                    );
                    classes_compared += 1;
                }
            }
            disturbed += 1;
            continue;
        }
        let Some((n, f, b)) = compare(sys, 1) else {
            continue;
        };
        systems += 1;
        triples += n;
        failed += f;
        bad.extend(b);
    }
    eprintln!(
        "{systems} undisturbed axis-form systems: {triples} triples, {failed} undecided, {} \
         disagreements; {disturbed} disturbed: {classes_compared} classes equal to the general path's",
        bad.len()
    );
    assert!(failed * 50 <= triples, "{failed} undecided");
    assert!(bad.is_empty(), "{:#?}", &bad[..bad.len().min(5)]);
    assert!(
        systems >= 3 && disturbed >= 3,
        "{systems} and {disturbed} systems"
    );
    assert!(triples >= 700, "only {triples} triples");
    assert!(classes_compared >= 1_000, "only {classes_compared} classes");
}
