//! The incremental transitions of a refined cover equal the transitions computed from
//! scratch, round after round.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use pwac::abstraction::adaptive::{Adaptive, RefineOperator};
use pwac::abstraction::Planar;
use pwac::polytope::SplitPolicy;

fn system(src: &str) -> pwac::model::System {
    let p = pwac::lower::compile_str("t.pwa", src).expect("compiles");
    p.systems.into_iter().next().expect("a system")
}

#[test]
fn incremental_equals_scratch_on_pola2013() {
    let src = std::fs::read_to_string("examples/pola2013.pwa").unwrap();
    let sys = system(&src);
    let b = Planar::new(&sys).unwrap();
    for op in [RefineOperator::Split, RefineOperator::BisimSplit] {
        let mut ad = Adaptive::new(&b, &sys, SplitPolicy::default())
            .unwrap()
            .unwrap();
        for round in 0..5 {
            let mut kept = ad.transitions_kept();
            kept.sort();
            let mut scratch = ad.transitions_from_scratch().unwrap();
            scratch.sort();
            assert_eq!(kept, scratch, "{op:?} round {round}");
            let (_, slots) = ad.abstraction();
            // refine every other cell
            let picks: Vec<usize> = slots.iter().copied().step_by(2).collect();
            ad.refine(&picks, op).unwrap();
        }
    }
}

/// Cuts every other cell along a rotating axis for three rounds, then joins the pieces back
/// in batches, deepest cuts first; after every join the kept transitions equal the ones
/// computed from scratch and the cells still fill X_0. Joined all the way back, the cover
/// is X_0 again: the same cell names and the same transitions.
fn joins_keep_exact_transitions<B: pwac::abstraction::Backend>(
    b: &B,
    sys: &pwac::model::System,
    what: &str,
) {
    use std::collections::BTreeMap;
    let mut ad = Adaptive::new(b, sys, SplitPolicy::default())
        .unwrap()
        .unwrap();
    let dim = sys.x.dim();
    let named = |ad: &Adaptive<B>| {
        let (abs, _) = ad.abstraction();
        let mut cells: Vec<String> = abs.cells.iter().map(|c| c.name.clone()).collect();
        cells.sort();
        let mut pairs: Vec<(String, String)> = abs
            .transitions
            .iter()
            .map(|t| {
                (
                    abs.state_name(t.from).to_string(),
                    abs.state_name(t.to).to_string(),
                )
            })
            .collect();
        pairs.sort();
        pairs.dedup();
        (cells, pairs)
    };
    let volume = |ad: &Adaptive<B>| ad.live().iter().map(|&s| ad.volume(s)).sum::<f64>();
    let start = named(&ad);
    let v0 = volume(&ad);
    // (the whole's slot, its cell, its pieces' slots)
    let mut cuts: Vec<(usize, B::C, Vec<usize>)> = Vec::new();
    for round in 0..3 {
        let picks: Vec<usize> = ad.live().into_iter().step_by(2).collect();
        let axes: BTreeMap<usize, usize> = picks.iter().map(|&s| (s, (s + round) % dim)).collect();
        let wholes: Vec<(usize, B::C)> = picks.iter().map(|&s| (s, ad.cell(s).clone())).collect();
        let step = ad
            .refine_with(&picks, RefineOperator::Split, &axes)
            .unwrap();
        for (s, c) in wholes {
            if let Some(pieces) = step.children.get(&s) {
                cuts.push((s, c, pieces.clone()));
            }
        }
    }
    assert!(ad.len() > start.0.len(), "{what}: the rounds cut cells");
    let mut batch = 0;
    loop {
        let ready: Vec<usize> = (0..cuts.len())
            .filter(|&k| !cuts[k].2.is_empty() && cuts[k].2.iter().all(|&p| ad.is_live(p)))
            .collect();
        if ready.is_empty() {
            break;
        }
        // Half of the ready cuts in odd batches, so joined and untouched cells meet.
        let take: Vec<usize> = if batch % 2 == 1 && ready.len() > 1 {
            ready.iter().copied().step_by(2).collect()
        } else {
            ready
        };
        let groups = take
            .iter()
            .map(|&k| (cuts[k].2.clone(), cuts[k].1.clone()))
            .collect();
        let (slots, _) = ad.join(groups).unwrap();
        for (&k, j) in take.iter().zip(slots) {
            let j = j.expect("a group of pieces");
            let old = cuts[k].0;
            cuts[k].2.clear();
            for cut in cuts.iter_mut() {
                for p in cut.2.iter_mut() {
                    if *p == old {
                        *p = j;
                    }
                }
            }
        }
        let mut kept = ad.transitions_kept();
        kept.sort();
        let mut scratch = ad.transitions_from_scratch().unwrap();
        scratch.sort();
        assert_eq!(kept, scratch, "{what}: batch {batch}");
        assert!(
            (volume(&ad) - v0).abs() <= 1e-9 * v0,
            "{what}: batch {batch} volume"
        );
        batch += 1;
    }
    assert_eq!(named(&ad), start, "{what}: joined back to X_0");
}

#[test]
fn joined_pieces_keep_exact_transitions_and_join_back_to_the_first_cover() {
    let src = std::fs::read_to_string("examples/pola2013.pwa").unwrap();
    let sys = system(&src);
    joins_keep_exact_transitions(&Planar::new(&sys).unwrap(), &sys, "pola2013, planar");
    joins_keep_exact_transitions(
        &pwac::abstraction::Engine::new(&sys).unwrap(),
        &sys,
        "pola2013, engine",
    );
    // A discrete input: transitions and exits per value.
    let src = std::fs::read_to_string("examples/dcdc.pwa").unwrap();
    let sys = system(&src);
    joins_keep_exact_transitions(&Planar::new(&sys).unwrap(), &sys, "dcdc, planar");
    // Three dimensions, two modes.
    let src = std::fs::read_to_string("examples/mpt_pwa3d.pwa").unwrap();
    let sys = system(&src);
    joins_keep_exact_transitions(
        &pwac::abstraction::Engine::new(&sys).unwrap(),
        &sys,
        "mpt_pwa3d, engine",
    );
}

/// A co-safe refinement joins pieces back once its rounds stop (docs/semantics.md,
/// "Joining pieces back"). With the check on, after every level of joins the incremental
/// games equal full solves, and on the last cover the kept transitions and every cell's
/// cached classes (a joined whole's included, on its own input grid) equal those computed
/// from scratch. The joining removed cells, its row says so, and it cost no coverage.
#[test]
fn cosafe_joins_keep_exact_transitions_and_classes() {
    use pwac::model::{Semantics, SpecBody};
    use pwac::refine::{refine, RefineOptions, Task};
    for (file, name) in [
        ("benches/data/nd/door2d.pwa", "through"),
        ("examples/rover_dock.pwa", "park"),
    ] {
        let p = pwac::lower::compile_str(file, &std::fs::read_to_string(file).unwrap()).unwrap();
        let sys = &p.systems[0];
        let spec = p.specs.iter().find(|s| s.name == name).unwrap();
        assert!(matches!(spec.body, SpecBody::Ltl(_)));
        let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
        let tasks = vec![Task {
            spec,
            semantics: Semantics::Game,
            grid: sys.controller.inputs_grid,
            dfa: pwac::synthesis::spec_dfa(&spec.body, &props).unwrap(),
        }];
        let opts = RefineOptions {
            target_coverage: sys.abstraction.target_coverage.unwrap() / 100.0,
            max_seconds: 120.0,
            verify_game: true,
            ..RefineOptions::default()
        };
        let r = refine(sys, &tasks, &opts).unwrap();
        assert_eq!(r.game_mismatches, 0, "{file}: differs from scratch");
        assert_eq!(r.class_mismatches, 0, "{file}: classes differ from scratch");
        let rounds = &r.abstraction.rounds;
        let (last, before) = (&rounds[rounds.len() - 1], &rounds[rounds.len() - 2]);
        assert!(last.joined > 0, "{file}: nothing joined");
        assert_eq!(
            before.states - last.states,
            last.joined,
            "{file}: joined row"
        );
        assert_eq!(last.states, r.abstraction.cells.len(), "{file}: cells");
        assert!(
            r.controllers[0].coverage >= before.coverage[0].1 - 1e-12,
            "{file}: joining cost coverage"
        );
        assert!(
            (r.controllers[0].coverage - opts.target_coverage).abs() < 1e-6,
            "{file}: the exact limit"
        );
    }
}
