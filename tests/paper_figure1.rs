//! The paper's Figure 1 and Table 1, reproduced exactly (docs/semantics.md): A_0 (Figure 1(a)),
//! A_1 edge for edge (Figure 1(b), the paper's numbering X_1^1..X_1^14), and the state counts
//! and granularities of the Table for M = 1..3.
//!
//! The cells of the figure are matched to ours by geometry. Their boxes are derived by hand
//! from the dynamics (see the comments): X1 ∩ Pre(X3) = [-3,-1]×[0,1.4] and X1 ∩ Pre(X4) =
//! [-3,-1]×[1.4,2] (m1 has B = 0; x2' = -0.5 x2 + 0.7 ≥ 0 iff x2 ≤ 1.4), each halved in x1;
//! X2 ∩ Pre(X2) = X2 (its image stays in [-0.325,0.525]×[0.35,0.85]), halved in x2 (a tie,
//! to the last axis); X3 ∩ Pre(X1) = [1,1.90625]×[0,2] (0.8 x1 - 2.5 + 0.1 u1 <= -1 for some
//! u1 iff x1 <= 1.525/0.8) and X3 ∩ Pre(X2) = [1.84375,3]×[0,2] (iff x1 >= 1.475/0.8), each
//! halved in x2; X4 ∩ Pre(X2) = [-3,-2.875]×[-2,0] (0.2 x1 + 1.7 + 0.5 u1 <= 1 iff
//! x1 <= -0.575/0.2), halved in x2, and X4 ∩ Pre(X3) = X4, halved in x1.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::paper_support;

use pwac::abstraction::{build, Abstraction, BuildOptions};

/// The figure's cells X_1^1..X_1^14 as boxes `[lo1, lo2, hi1, hi2]`, in the paper's order.
const FIG1B_CELLS: [[f64; 4]; 14] = [
    [-3.0, 0.0, -2.0, 1.4],     // 1: X1 ∩ Pre(X3), left
    [-2.0, 0.0, -1.0, 1.4],     // 2: X1 ∩ Pre(X3), right
    [-3.0, 1.4, -2.0, 2.0],     // 3: X1 ∩ Pre(X4), left
    [-2.0, 1.4, -1.0, 2.0],     // 4: X1 ∩ Pre(X4), right
    [-1.0, 0.0, 1.0, 1.0],      // 5: X2, lower
    [-1.0, 1.0, 1.0, 2.0],      // 6: X2, upper
    [1.0, 0.0, 1.90625, 1.0],   // 7: X3 ∩ Pre(X1), lower
    [1.0, 1.0, 1.90625, 2.0],   // 8: X3 ∩ Pre(X1), upper
    [1.84375, 0.0, 3.0, 1.0],   // 9: X3 ∩ Pre(X2), lower
    [1.84375, 1.0, 3.0, 2.0],   // 10: X3 ∩ Pre(X2), upper
    [-3.0, -2.0, -2.875, -1.0], // 11: X4 ∩ Pre(X2), lower
    [-3.0, -1.0, -2.875, 0.0],  // 12: X4 ∩ Pre(X2), upper
    [-3.0, -2.0, 0.0, 0.0],     // 13: X4 ∩ Pre(X3), left
    [0.0, -2.0, 3.0, 0.0],      // 14: X4 ∩ Pre(X3), right
];

/// The 30 edges of Figure 1(b), copied from the paper's tikz source.
const FIG1B_EDGES: [(usize, usize); 30] = [
    (1, 7),
    (1, 9),
    (2, 9),
    (3, 14),
    (4, 14),
    (5, 5),
    (6, 5),
    (7, 2),
    (7, 5),
    (8, 2),
    (8, 5),
    (9, 2),
    (9, 5),
    (10, 2),
    (10, 5),
    (10, 6),
    (11, 7),
    (11, 5),
    (12, 5),
    (12, 6),
    (12, 7),
    (12, 8),
    (13, 5),
    (13, 6),
    (13, 7),
    (13, 8),
    (14, 7),
    (14, 8),
    (14, 9),
    (14, 10),
];

/// Tolerance when matching a cell to a hand-derived box.
const MATCH_TOL: f64 = 1e-9;

/// The id of the cell equal to the box, by its vertices (a box has exactly 4 corners).
fn cell_of_box(a: &Abstraction, b: [f64; 4]) -> usize {
    let corners = [[b[0], b[1]], [b[2], b[1]], [b[2], b[3]], [b[0], b[3]]];
    let found: Vec<usize> = a
        .cells
        .iter()
        .filter(|c| {
            let p = c.poly.a();
            let n = c.poly.n_rows();
            // Every corner is in the cell, and the cell's volume is the box's.
            corners.iter().all(|x| {
                (0..n).all(|r| p[(r, 0)] * x[0] + p[(r, 1)] * x[1] <= c.poly.b()[r] + MATCH_TOL)
            }) && (c.volume - (b[2] - b[0]) * (b[3] - b[1])).abs() < MATCH_TOL
        })
        .map(|c| c.id)
        .collect();
    assert_eq!(found.len(), 1, "box {b:?} matches cells {found:?}");
    found[0]
}

#[test]
fn figure_1a_order_0() {
    let sys = paper_support::pola2013();
    let a = build(&sys, &BuildOptions::order(0)).expect("A_0");
    assert_eq!(a.cells.len(), 4);
    assert!(a.remainder.is_none());
    // Cells of X_0 are X1..X4; label i is region i and mode i.
    let boxes = [
        [-3.0, 0.0, -1.0, 2.0],
        [-1.0, 0.0, 1.0, 2.0],
        [1.0, 0.0, 3.0, 2.0],
        [-3.0, -2.0, 3.0, 0.0],
    ];
    let ids: Vec<usize> = boxes.iter().map(|b| cell_of_box(&a, *b)).collect();
    for (i, id) in ids.iter().enumerate() {
        assert_eq!(a.cells[*id].mode, i);
        assert_eq!(a.cells[*id].labels, vec![i]);
    }
    // Figure 1(a): X1→X4, X1→X3, X2→X2, X3→X2, X3→X1, X4→X3, X4→X2.
    let mut want: Vec<(usize, usize)> = [(1, 4), (1, 3), (2, 2), (3, 2), (3, 1), (4, 3), (4, 2)]
        .iter()
        .map(|(f, t)| (ids[f - 1], ids[t - 1]))
        .collect();
    want.sort();
    let got: Vec<(usize, usize)> = a.transitions.iter().map(|t| (t.from, t.to)).collect();
    assert_eq!(got, want);
}

#[test]
fn figure_1b_order_1_edge_for_edge() {
    let sys = paper_support::pola2013();
    let a = build(&sys, &BuildOptions::order(1)).expect("A_1");
    assert_eq!(a.cells.len(), 14);
    assert!(a.remainder.is_none());
    assert_eq!(a.transitions.len(), 30);
    let ids: Vec<usize> = FIG1B_CELLS.iter().map(|b| cell_of_box(&a, *b)).collect();
    let mut sorted = ids.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(
        sorted.len(),
        14,
        "the figure's cells are 14 distinct cells of ours"
    );
    let mut want: Vec<(usize, usize)> = FIG1B_EDGES
        .iter()
        .map(|(f, t)| (ids[f - 1], ids[t - 1]))
        .collect();
    want.sort();
    let got: Vec<(usize, usize)> = a.transitions.iter().map(|t| (t.from, t.to)).collect();
    assert_eq!(got, want);
    let o = &a.orders[1];
    assert_eq!((o.states, o.transitions), (14, 30));
    assert!((o.granularity - 3.0).abs() < 1e-12);
}

#[test]
fn table_orders_1_to_3() {
    let sys = paper_support::pola2013();
    let a = build(&sys, &BuildOptions::order(3)).expect("A_3");
    let states: Vec<usize> = a.orders.iter().map(|o| o.states).collect();
    let gran: Vec<f64> = a.orders.iter().map(|o| o.granularity).collect();
    for o in &a.orders {
        eprintln!(
            "order {} states {} transitions {} gran {} euclid {} lps {}",
            o.order, o.states, o.transitions, o.granularity, o.granularity_euclid, o.lps
        );
    }
    assert_eq!(&states[..3], &[4, 14, 48]);
    assert!((gran[1] - 3.0).abs() < 1e-12);
    assert!((gran[2] - 2.0).abs() < 1e-12);
    assert!((gran[3] - 1.5).abs() < 1e-12);
}

#[test]
fn the_example_file_is_the_papers_system() {
    // The abstraction of the parsed example equals the one of the hand-built system.
    let a = build(&paper_support::pola2013(), &BuildOptions::order(2)).expect("parsed");
    let b = build(&paper_support::pola2013_by_hand(), &BuildOptions::order(2)).expect("by hand");
    assert_eq!(a.cells.len(), b.cells.len());
    for (c, d) in a.cells.iter().zip(&b.cells) {
        assert_eq!((c.mode, &c.labels), (d.mode, &d.labels));
        assert_eq!(c.poly, d.poly);
    }
    let ea: Vec<_> = a
        .transitions
        .iter()
        .map(|t| (t.from, t.to, t.inputs.clone()))
        .collect();
    let eb: Vec<_> = b
        .transitions
        .iter()
        .map(|t| (t.from, t.to, t.inputs.clone()))
        .collect();
    assert_eq!(ea, eb);
}
