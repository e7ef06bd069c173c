//! The automata of [`super`] written out as explicit automata: each state's diagram split
//! into edges (a guard per successor), within the edge limit.

use super::*;

/// A state's diagram is split into per-target letter sets by its paths when it has at most
/// this many per node (a tree-like diagram, where each path is a guard's cube), and by
/// [`Dd::value_sets`] otherwise (a diagram with much sharing has exponentially many paths).
const PATHS_PER_NODE: usize = 2;

/// The targets of a terminal value: the value itself (a DFA), or the members of the set it
/// names (an NFA).
fn push_targets(sets: Option<&Sets>, v: u32, out: &mut Vec<usize>) {
    match sets {
        None => out.push(v as usize),
        Some(sets) => out.extend(sets.get(v).iter().map(|&t| t as usize)),
    }
}

/// The letters of an edge: one cube (the only path to the target), or a set.
enum Letters {
    Cube(Cube),
    Set(Node),
}

/// The edges of one state as (target, letters), sorted by target.
fn state_edges(dd: &mut Dd, delta: Node, sets: Option<&Sets>) -> Vec<(usize, Letters)> {
    let mut targets = Vec::new();
    let budget = PATHS_PER_NODE * dd.size(delta) + 2;
    let Some(paths) = dd.paths(delta, budget) else {
        let mut by_target: BTreeMap<usize, Node> = BTreeMap::new();
        for (v, letters) in dd.value_sets(delta) {
            targets.clear();
            push_targets(sets, v, &mut targets);
            for &t in &targets {
                let g = by_target.entry(t).or_insert(FALSE);
                *g = dd.or(*g, letters);
            }
        }
        return by_target
            .into_iter()
            .map(|(t, g)| (t, Letters::Set(g)))
            .collect();
    };
    // The paths to one target are disjoint cubes; a single one is the guard itself.
    let mut cubes: Vec<(usize, Cube)> = Vec::with_capacity(paths.len());
    for (v, cube) in paths {
        targets.clear();
        push_targets(sets, v, &mut targets);
        cubes.extend(targets.iter().map(|&t| (t, cube)));
    }
    cubes.sort_by_key(|&(t, _)| t);
    let mut out = Vec::new();
    for group in cubes.chunk_by(|a, b| a.0 == b.0) {
        let letters = if let [(_, c)] = group {
            Letters::Cube(*c)
        } else {
            let cs: Vec<Cube> = group.iter().map(|&(_, c)| c).collect();
            Letters::Set(dd.cubes_set(&cs))
        };
        out.push((group[0].0, letters));
    }
    out
}

/// The edges of an automaton with guards, checked against the transition limit.
fn edges_of(
    dd: &mut Dd,
    delta: &[Node],
    sets: Option<&Sets>,
    prop_map: &[usize],
    lim: &Limits,
) -> Result<Vec<Edge>, LtlError> {
    let mut out = Vec::new();
    for (q, &d) in delta.iter().enumerate() {
        let by_target = state_edges(dd, d, sets);
        if out.len() + by_target.len() > lim.transitions {
            return Err(too_large("transitions", lim.transitions));
        }
        for (t, letters) in by_target {
            // A cube's irredundant cover is the cube itself.
            let guard = match letters {
                Letters::Cube(c) => guard_of_cubes(vec![c], prop_map),
                Letters::Set(set) => dd.guard(set, prop_map),
            };
            out.push(Edge {
                from: q,
                to: t,
                guard,
            });
        }
        if dd.memo_len() > MEMO_LIMIT {
            dd.clear_memo();
        }
        if dd.exhausted() {
            return Err(too_large("decision-diagram nodes", lim.nodes));
        }
    }
    Ok(out)
}

/// One edge per pair of a state and a distinct successor: checks their number against the
/// limit before any guard is built.
fn check_edges(succ: &[Vec<usize>], lim: &Limits) -> Result<(), LtlError> {
    if succ.iter().map(Vec::len).sum::<usize>() > lim.transitions {
        return Err(too_large("transitions", lim.transitions));
    }
    Ok(())
}

/// The [`Automaton`] of a symbolic DFA over variables printed as propositions
/// `prop_map[i]` of `propositions`.
pub(crate) fn dfa_automaton(
    d: &SymDfa,
    dd: &mut Dd,
    propositions: Vec<String>,
    prop_map: &[usize],
    lim: &Limits,
) -> Result<Automaton, LtlError> {
    let n = d.accepting.len();
    let succ = dfa_targets(d, dd);
    check_edges(&succ, lim)?;
    let live = live(n, &d.accepting, &succ);
    let transitions = edges_of(dd, &d.delta, None, prop_map, lim)?;
    Ok(Automaton {
        kind: Kind::Dfa,
        propositions,
        states: (0..n)
            .map(|q| State {
                accepting: d.accepting[q],
                sink: !live[q],
            })
            .collect(),
        initial: vec![d.initial],
        transitions,
    })
}

/// The [`Automaton`] of a symbolic NFA (see [`dfa_automaton`]).
pub(crate) fn nfa_automaton(
    a: &SymNfa,
    dd: &mut Dd,
    sets: &Sets,
    propositions: Vec<String>,
    prop_map: &[usize],
    lim: &Limits,
) -> Result<Automaton, LtlError> {
    let n = a.accepting.len();
    let succ = nfa_targets(a, dd, sets);
    check_edges(&succ, lim)?;
    let live = live(n, &a.accepting, &succ);
    let transitions = edges_of(dd, &a.delta, Some(sets), prop_map, lim)?;
    Ok(Automaton {
        kind: Kind::Nfa,
        propositions,
        states: (0..n)
            .map(|q| State {
                accepting: a.accepting[q],
                sink: !live[q],
            })
            .collect(),
        initial: vec![a.initial],
        transitions,
    })
}
