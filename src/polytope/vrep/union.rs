//! The exact volume of a union of V-polytopes: each minus the earlier ones its box meets, as
//! disjoint clipped pieces.

use super::*;

/// `vol(∪ polys)`, exactly: each polytope minus the earlier ones that its box meets, the
/// difference as disjoint clipped pieces (`P \ Q = ∪_k P ∩ {q_1..q_{k-1} hold, q_k fails}`).
pub fn union_volume(polys: &[VPoly]) -> Result<f64> {
    let boxes: Vec<(Vec<f64>, Vec<f64>)> = polys.iter().map(|p| p.bbox()).collect();
    let mut total = 0.0;
    for i in 0..polys.len() {
        let mut pieces = vec![polys[i].clone()];
        for j in 0..i {
            let (li, hi) = &boxes[i];
            let (lj, hj) = &boxes[j];
            if (0..li.len()).any(|k| li[k] >= hj[k] || lj[k] >= hi[k]) {
                continue;
            }
            let mut next = Vec::new();
            for piece in &pieces {
                difference(piece, &polys[j], &mut next)?;
            }
            pieces = next;
            if pieces.is_empty() {
                break;
            }
        }
        total += pieces.iter().map(VPoly::volume).sum::<f64>();
    }
    Ok(total)
}

/// Full-dimensional pieces of `p \ q`, disjoint up to measure zero.
fn difference(p: &VPoly, q: &VPoly, out: &mut Vec<VPoly>) -> Result<()> {
    let mut cur = p.clone();
    for HalfSpace { a, b } in q.facets() {
        let neg: Vec<f64> = a.iter().map(|v| -v).collect();
        if let Some(piece) = cur.clip(&[HalfSpace::new(neg, -b)])? {
            out.push(piece);
        }
        match cur.clip(&[HalfSpace::new(a, b)])? {
            Some(c) => cur = c,
            None => return Ok(()),
        }
    }
    Ok(())
}
