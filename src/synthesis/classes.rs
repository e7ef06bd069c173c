//! Input classes: the sets of inputs between which a controller chooses at a cell, each with
//! the successor states its inputs can lead to.
//!
//! Two kinds (docs/semantics.md, "Controllers"):
//! - **label components** (the paper's Definition SymbContrDef): the graph on the input sets V
//!   of the cell's transitions (the paper's labels), with an edge when two overlap, and its
//!   connected components; a component's inputs are the union of its input sets, its successors the
//!   targets of its transitions. The cell's exit sets are nodes too, with the target "outside X": a
//!   component that meets one can leave X ([`InputClass::leaves`]).
//! - **grid classes** (`inputs grid K`): the cells `G` of a K-per-axis grid of U's bounding
//!   box (intersected with U); successor `k` of `G` iff
//!   `X^j ∩ {x : ∃u ∈ G, A x + B u + f ∈ X^k}` is full-dimensional, decided exactly; only the
//!   transitions `j → k` of A_M are candidates (no other `k` can qualify). With a disturbance
//!   `w ∈ W`, the test is `∃u ∈ G, ∃w ∈ W, A x + B u + E w + f ∈ X^k`: the same test for the
//!   lifted input set `G × W` and `[B E]`.

pub use super::grid::{
    grid_classes, grid_classes_with, input_grid, lift_map, MAX_VERTEX_CLASS_INPUTS,
};
use super::grid::{grid_classes_at, GridCells, LazyVertices};
use super::Result;
use crate::abstraction::{Abstraction, Cell};
use crate::model::System;
use crate::polytope::{boxes_apart, Polytope, Prepared};
use rayon::prelude::*;
use std::sync::Arc;

/// How "V ∩ V' ≠ ∅" between two input sets is decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Overlap {
    /// The intersection is full-dimensional (docs/semantics.md: touching along a face never
    /// counts). The default.
    #[default]
    FullDim,
    /// The closed sets share a point (the literal reading of the paper's "≠ ∅").
    Closed,
}

/// How the input classes of every cell are formed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClassChoice {
    /// The connected components of the label graph.
    Components(Overlap),
    /// The cells of a K-per-axis grid of U.
    Grid(usize),
}

/// One input class of one cell.
#[derive(Debug, Clone, PartialEq)]
pub struct InputClass {
    /// Its inputs: the union of these polytopes (in u-space); a grid class shares the grid's.
    pub inputs: Vec<Arc<Polytope>>,
    /// The states its inputs can lead to (sorted; may include the remainder).
    pub successors: Vec<usize>,
    /// Some of its inputs can take some state of the cell out of X.
    pub leaves: bool,
    /// The value of the discrete input its inputs go with (`None` without one): the class
    /// is that value and any of its inputs.
    pub choice: Option<usize>,
}

/// Per state id (cells, then the remainder), the indices of its outgoing transitions.
pub fn outgoing(abs: &Abstraction) -> Vec<Vec<usize>> {
    let n = abs.cells.len() + usize::from(abs.remainder.is_some());
    let mut out = vec![Vec::new(); n];
    for (i, t) in abs.transitions.iter().enumerate() {
        if let Some(v) = out.get_mut(t.from) {
            v.push(i);
        }
    }
    out
}

/// Do two input sets overlap? With no inputs (`m == 0`) there is a single input, so
/// every pair overlaps.
pub fn meets(a: &Polytope, b: &Polytope, overlap: Overlap) -> Result<bool> {
    if a.dim() == 0 {
        return Ok(true);
    }
    let both = a.intersect(b)?;
    Ok(match overlap {
        Overlap::FullDim => both.is_full_dim()?,
        Overlap::Closed => !both.is_empty()?,
    })
}

/// The input classes of every cell (indexed like `abs.cells`), computed in parallel; the
/// result does not depend on the thread count.
pub fn classes(
    system: &System,
    abs: &Abstraction,
    choice: ClassChoice,
) -> Result<Vec<Vec<InputClass>>> {
    let every: Vec<usize> = (0..abs.cells.len()).collect();
    classes_of(system, abs, choice, &every)
}

/// The input classes of the listed cells only (in the order listed), for a cover refined
/// cell by cell: the classes of a cell depend on its own transitions, exits and successors'
/// geometry, so the other cells' classes can be kept from an earlier round.
pub fn classes_of(
    system: &System,
    abs: &Abstraction,
    choice: ClassChoice,
    cells: &[usize],
) -> Result<Vec<Vec<InputClass>>> {
    let out = outgoing(abs);
    let grid_cells = match choice {
        ClassChoice::Grid(k) => Some(input_grid(&system.u, k)?),
        ClassChoice::Components(_) => None,
    };
    let grid = grid_cells.as_deref().map(GridCells::new);
    // Every cell is the target of many transitions: in 2-D its vertices are found once, not
    // once per transition and grid cell.
    let vertices = (grid.is_some() && system.x.dim() == 2).then(|| LazyVertices::new(abs));
    cells
        .par_iter()
        .map(|&id| {
            let cell = &abs.cells[id];
            let ts = out.get(id).map(Vec::as_slice).unwrap_or(&[]);
            match (&grid, choice) {
                (Some(g), _) => grid_classes_at(system, abs, cell, ts, g, true, vertices.as_ref()),
                (None, ClassChoice::Components(o)) => label_components(abs, cell, ts, o),
                (None, ClassChoice::Grid(_)) => unreachable!("the grid is built for Grid"),
            }
        })
        .collect()
}

/// Grid classes (`inputs grid k`) of some cells, each tested against only some of its
/// transitions (`(cell id, transition indices)`): for a cell whose other successors are known
/// from an earlier cover, only the new targets need the exact test.
pub fn grid_classes_on(
    system: &System,
    abs: &Abstraction,
    k: usize,
    jobs: &[(usize, Vec<usize>)],
) -> Result<Vec<Vec<InputClass>>> {
    let grid_cells = input_grid(&system.u, k)?;
    let grid = GridCells::new(&grid_cells);
    let vertices = (system.x.dim() == 2).then(|| LazyVertices::new(abs));
    jobs.par_iter()
        .map(|(id, ts)| {
            grid_classes_at(
                system,
                abs,
                &abs.cells[*id],
                ts,
                &grid,
                true,
                vertices.as_ref(),
            )
        })
        .collect()
}

/// The connected components of a cell's label graph (Definition SymbContrDef), exit sets
/// included as nodes. Components are ordered by their first transition.
///
/// The components depend on the graph only, not on the order its edges are found, so the
/// search is free to test few pairs: each node, in index order, is tested against the members
/// of each component found so far until one meets it (one hit joins the component), and
/// components whose box misses the node's are skipped whole. Labels of big cells run into the
/// hundreds and usually form a single component, so most nodes join after a few tests instead
/// of being tested against every other node. Every test is `meets(lower index, higher index)`,
/// as in the plain all-pairs loop, so borderline answers cannot depend on the search order.
///
/// With a discrete input, each value has its own graph (its transitions and the exits of its
/// mode): a class is one value and a component of its input sets.
pub fn label_components(
    abs: &Abstraction,
    cell: &Cell,
    ts: &[usize],
    overlap: Overlap,
) -> Result<Vec<InputClass>> {
    if cell.choices.is_empty() {
        return components_of(abs, ts, &cell.exits, None, overlap);
    }
    let mut out = Vec::new();
    for (v, ch) in cell.choices.iter().enumerate() {
        let of_v: Vec<usize> = ts
            .iter()
            .copied()
            .filter(|&t| abs.transitions[t].value() == Some(v))
            .collect();
        out.extend(components_of(abs, &of_v, &ch.exits, Some(v), overlap)?);
    }
    Ok(out)
}

/// The classes of one label graph: the input sets of `ts` and the exit sets `exits`.
fn components_of(
    abs: &Abstraction,
    ts: &[usize],
    exits: &[Polytope],
    choice: Option<usize>,
    overlap: Overlap,
) -> Result<Vec<InputClass>> {
    // Nodes 0..ts.len() are the input sets, then one node per exit set.
    let sets: Vec<&Polytope> = ts.iter().map(|&t| &*abs.transitions[t].inputs).collect();
    let nodes: Vec<&Polytope> = sets.iter().copied().chain(exits.iter()).collect();
    let comp_of = components(&nodes, sets.len(), overlap)?;
    let mut classes: Vec<InputClass> = Vec::new();
    let mut inputs: Vec<super::PolyList> = Vec::new();
    let mut class_of_comp: std::collections::BTreeMap<usize, usize> = Default::default();
    for (i, &t) in ts.iter().enumerate() {
        let c = *class_of_comp.entry(comp_of[i]).or_insert_with(|| {
            classes.push(InputClass {
                inputs: Vec::new(),
                successors: Vec::new(),
                leaves: false,
                choice,
            });
            inputs.push(super::PolyList::default());
            classes.len() - 1
        });
        let class = &mut classes[c];
        class.successors.push(abs.transitions[t].to);
        inputs[c].push(&abs.transitions[t].inputs);
    }
    for comp in &comp_of[sets.len()..] {
        if let Some(&c) = class_of_comp.get(comp) {
            classes[c].leaves = true;
        }
    }
    for (c, ins) in classes.iter_mut().zip(inputs) {
        c.inputs = ins.into_shared();
        c.successors.sort_unstable();
        c.successors.dedup();
    }
    Ok(classes)
}

/// One component of the label graph while it is being searched.
struct Component {
    /// Its nodes, ascending.
    members: Vec<usize>,
    /// The box of its members' boxes and the largest row scale among them (`None`: some
    /// member has no box, so the component is never skipped).
    hull: Option<(Vec<f64>, Vec<f64>, f64)>,
}

/// Per node, the id of its connected component in the graph with an edge `a < b` iff
/// `meets(nodes[a], nodes[b])`, except between two nodes `>= n_sets` (exit sets never join
/// two exits directly: that edge changes nothing that matters, only components with input sets
/// become classes).
fn components(nodes: &[&Polytope], n_sets: usize, overlap: Overlap) -> Result<Vec<usize>> {
    let n = nodes.len();
    // With no inputs there is a single input: every pair overlaps.
    if nodes.first().is_some_and(|p| p.dim() == 0) {
        return Ok(vec![0; n]);
    }
    let prepared: Vec<Prepared> = match overlap {
        Overlap::FullDim => nodes
            .iter()
            .map(|p| Prepared::new(p))
            .collect::<std::result::Result<_, _>>()?,
        Overlap::Closed => Vec::new(),
    };
    let test = |a: usize, b: usize| -> Result<bool> {
        match overlap {
            Overlap::FullDim => Ok(prepared[a].meets_full_dim(&prepared[b])?),
            Overlap::Closed => meets(nodes[a], nodes[b], overlap),
        }
    };
    let mut comps: Vec<Component> = Vec::new();
    for v in 0..n {
        let vbox = prepared.get(v).and_then(Prepared::bbox);
        let vscale = prepared.get(v).map_or(1.0, Prepared::scale);
        let mut hits = Vec::new();
        for (ci, comp) in comps.iter().enumerate() {
            if let (Some((lo, hi, s)), Some((vl, vh))) = (&comp.hull, vbox) {
                if boxes_apart(lo, hi, vl, vh, s.max(vscale)) {
                    continue;
                }
            }
            for &u in &comp.members {
                if u >= n_sets && v >= n_sets {
                    continue;
                }
                if test(u, v)? {
                    hits.push(ci);
                    break;
                }
            }
        }
        let mut joined = Component {
            members: vec![v],
            hull: vbox.map(|(l, h)| (l.to_vec(), h.to_vec(), vscale)),
        };
        // Remove the hit components from the back, so that the indices stay valid.
        for &ci in hits.iter().rev() {
            let c = comps.remove(ci);
            joined.members.extend(c.members);
            joined.hull = match (joined.hull, c.hull) {
                (Some((mut l, mut h, s)), Some((cl, ch, cs))) => {
                    for k in 0..l.len() {
                        l[k] = l[k].min(cl[k]);
                        h[k] = h[k].max(ch[k]);
                    }
                    Some((l, h, s.max(cs)))
                }
                _ => None,
            };
        }
        joined.members.sort_unstable();
        comps.push(joined);
    }
    let mut comp_of = vec![0; n];
    for (ci, c) in comps.iter().enumerate() {
        for &m in &c.members {
            comp_of[m] = ci;
        }
    }
    Ok(comp_of)
}
