//! The level-by-level winner search (eq. 12.3), the exhaustive search over a flat map for
//! comparison, and the nearest-unit kernels both use.

use crate::som::Level;
use crate::{MAX_DEPTH, NestedSom};

/// The winner of a level-by-level search.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Winner {
    /// Local index of the winning unit in its lattice, per level.
    pub(crate) path: [u32; MAX_DEPTH],
    /// Global node index of the winning unit, per level.
    nodes: [u32; MAX_DEPTH],
    /// Number of levels.
    depth: u8,
}

impl Winner {
    /// Local indices of the winning units, top level first.
    #[must_use]
    pub fn path(&self) -> &[u32] {
        &self.path[..self.depth as usize]
    }

    /// Global node index of the winner at each level, top first.
    #[must_use]
    pub fn nodes(&self) -> &[u32] {
        &self.nodes[..self.depth as usize]
    }

    /// Index of the winning leaf.
    #[must_use]
    pub fn leaf(&self) -> usize {
        self.nodes[self.depth as usize - 1] as usize
    }

    /// Global node index of the winner at `level`.
    #[must_use]
    pub fn node(&self, level: usize) -> usize {
        self.nodes()[level] as usize
    }
}

impl NestedSom {
    /// The level-by-level winner (eq. 12.3): at each level, the unit nearest to the input's
    /// slice among the units of the lattice held by the previous level's winner. Costs the sum
    /// of the lattice sizes, not their product.
    ///
    /// # Panics
    /// If `x` does not have `input_dim` components.
    #[track_caller]
    #[must_use]
    pub fn winner(&self, x: &[f64]) -> Winner {
        assert_eq!(x.len(), self.input_dim, "input has the wrong dimension");
        let mut w = Winner { path: [0; MAX_DEPTH], nodes: [0; MAX_DEPTH], depth: self.levels.len() as u8 };
        let mut parent = 0usize;
        for (k, level) in self.levels.iter().enumerate() {
            let size = level.lattice.size();
            let xs = &x[level.spec.input.clone()];
            let first = parent * size;
            let (best, _) = nearest(level, xs, first..first + size);
            w.path[k] = (best - first) as u32;
            w.nodes[k] = best as u32;
            parent = best;
        }
        w
    }

    /// The leaf whose full prototype (the concatenation of its own and its ancestors' weights)
    /// is nearest to `x`: the exhaustive search over a flat map of `leaf_count()` units, for
    /// comparison with [`NestedSom::winner`]. Returns the leaf and its squared distance.
    ///
    /// # Panics
    /// If `x` does not have `input_dim` components.
    #[track_caller]
    #[must_use]
    pub fn exhaustive_winner(&self, x: &[f64]) -> (usize, f64) {
        assert_eq!(x.len(), self.input_dim, "input has the wrong dimension");
        let mut best = (0, f64::INFINITY);
        let leaves = self.leaf_count();
        for leaf in 0..leaves {
            let mut d = 0.0;
            let mut node = leaf;
            for level in self.levels.iter().rev() {
                d += distance2(&x[level.spec.input.clone()], level.weight(node));
                node /= level.lattice.size();
            }
            if d < best.1 {
                best = (leaf, d);
            }
        }
        best
    }
}

/// Index and squared distance of the node in `range` nearest to `x`.
pub(crate) fn nearest(level: &Level, x: &[f64], range: std::ops::Range<usize>) -> (usize, f64) {
    match x.len() {
        2 => nearest_fixed::<2>(level, x, range),
        3 => nearest_fixed::<3>(level, x, range),
        4 => nearest_fixed::<4>(level, x, range),
        8 => nearest_fixed::<8>(level, x, range),
        _ => nearest_any(level, x, range),
    }
}

fn nearest_fixed<const L: usize>(level: &Level, x: &[f64], range: std::ops::Range<usize>) -> (usize, f64) {
    let x: &[f64; L] = x.try_into().expect("slice of the level's input length");
    let dist = |w: &[f64]| {
        let mut d = 0.0;
        for (a, b) in x.iter().zip(w) {
            d += (a - b) * (a - b);
        }
        d
    };
    let weights = &level.weights[range.start * L..range.end * L];
    if L == 4
        && let Some((i, d)) = crate::wide::nearest4(weights, x.as_slice().try_into().expect("4 values"))
    {
        return (range.start + i, d);
    }
    // Two units per round, with independent chains, then a branch-free choice.
    let (mut best_i, mut best_d) = (0usize, f64::INFINITY);
    let mut pairs = weights.chunks_exact(2 * L);
    let mut i = 0;
    for pair in pairs.by_ref() {
        let (d0, d1) = (dist(&pair[..L]), dist(&pair[L..]));
        let (j, d) = if d1 < d0 { (i + 1, d1) } else { (i, d0) };
        if d < best_d {
            (best_i, best_d) = (j, d);
        }
        i += 2;
    }
    let rest = pairs.remainder();
    if !rest.is_empty() {
        let d = dist(rest);
        if d < best_d {
            (best_i, best_d) = (i, d);
        }
    }
    (range.start + best_i, best_d)
}

fn nearest_any(level: &Level, x: &[f64], range: std::ops::Range<usize>) -> (usize, f64) {
    let len = x.len();
    let mut best = (range.start, f64::INFINITY);
    for (i, w) in level.weights[range.start * len..range.end * len].chunks_exact(len).enumerate() {
        let d = distance2(x, w);
        if d < best.1 {
            best = (range.start + i, d);
        }
    }
    best
}

/// Index of the second-nearest node in `range` (which has at least two nodes).
pub(crate) fn two_nearest(level: &Level, x: &[f64], range: std::ops::Range<usize>) -> (usize, usize) {
    let len = x.len();
    let (mut b1, mut d1, mut b2, mut d2) = (range.start, f64::INFINITY, range.start, f64::INFINITY);
    for (i, w) in level.weights[range.start * len..range.end * len].chunks_exact(len).enumerate() {
        let d = distance2(x, w);
        if d < d1 {
            (b2, d2) = (b1, d1);
            (b1, d1) = (range.start + i, d);
        } else if d < d2 {
            (b2, d2) = (range.start + i, d);
        }
    }
    (b1, b2)
}

#[inline]
pub(crate) fn distance2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}
