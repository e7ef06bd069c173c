//! A list of points of `R^n` in one flat buffer (point `i` is `data[i n .. (i + 1) n]`): the
//! vertices of a [`super::VPoly`] and the candidates of its clips.
//!
//! Why flat: the engine makes and drops millions of small polytopes (every clip of a lifted
//! set of an input set is one), and with a `Vec` per vertex, malloc and free were a fifth of its
//! instructions. One buffer per list is one allocation, and the scratch lists of the clip
//! (`Scratch` in `mod.rs`) are reused without any.

use std::ops::Index;

/// Points of `R^n`, stored flat (see the module docs).
#[derive(Clone, Default, PartialEq)]
pub struct Points {
    /// The dimension (the stride of `data`).
    n: usize,
    /// The coordinates, point after point.
    data: Vec<f64>,
}

impl Points {
    /// No points, in `R^n`.
    pub fn new(n: usize) -> Points {
        Points {
            n,
            data: Vec::new(),
        }
    }

    /// No points, in `R^n`, with room for `cap` of them.
    pub fn with_capacity(n: usize, cap: usize) -> Points {
        Points {
            n,
            data: Vec::with_capacity(n * cap),
        }
    }

    /// The points of a list of vectors of length `n`.
    pub fn from_vecs(n: usize, pts: &[Vec<f64>]) -> Points {
        let mut out = Points::with_capacity(n, pts.len());
        for p in pts {
            out.push(p);
        }
        out
    }

    /// The dimension of the points.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.data.len().checked_div(self.n).unwrap_or(0)
    }

    /// No points.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The first point.
    pub fn first(&self) -> Option<&[f64]> {
        self.iter().next()
    }

    /// The last point.
    pub fn last(&self) -> Option<&[f64]> {
        self.iter().next_back()
    }

    /// The points in order, as slices of length `n`.
    pub fn iter(&self) -> std::slice::ChunksExact<'_, f64> {
        self.data.chunks_exact(self.n.max(1))
    }

    /// The points as a `Vec` of vectors.
    pub fn to_vec(&self) -> Vec<Vec<f64>> {
        self.iter().map(<[f64]>::to_vec).collect()
    }

    /// Empties the list and makes it one of points of `R^n` (the buffer is kept).
    pub(crate) fn reset(&mut self, n: usize) {
        self.n = n;
        self.data.clear();
    }

    /// Appends a point (`p.len() == n`).
    pub(crate) fn push(&mut self, p: &[f64]) {
        debug_assert_eq!(p.len(), self.n);
        self.data.extend_from_slice(p);
    }

    /// Appends the point of the `n` coordinates of `p`.
    pub(crate) fn push_iter(&mut self, p: impl IntoIterator<Item = f64>) {
        let before = self.data.len();
        self.data.extend(p);
        debug_assert_eq!(self.data.len() - before, self.n);
    }

    /// The coordinates, point after point (to normalise them in place).
    pub(crate) fn coords_mut(&mut self) -> &mut [f64] {
        &mut self.data
    }
}

impl Index<usize> for Points {
    type Output = [f64];

    fn index(&self, i: usize) -> &[f64] {
        &self.data[i * self.n..(i + 1) * self.n]
    }
}

impl<'a> IntoIterator for &'a Points {
    type Item = &'a [f64];
    type IntoIter = std::slice::ChunksExact<'a, f64>;

    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl std::fmt::Debug for Points {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}
