//! The nested map: weights in contiguous per-level arrays, level-by-level winner search and the
//! hierarchical adaptation rule.

use rand::{Rng, RngExt};

use crate::{HierarchySpec, Lattice, LevelSpec, MAX_DEPTH, SpecError};

/// One level's state: its lattice and the weights of all its nodes.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Level {
    pub(crate) spec: LevelSpec,
    pub(crate) lattice: Lattice,
    /// Number of nodes at this level in the whole hierarchy (product of the lattice sizes of
    /// this level and all above).
    pub(crate) nodes: usize,
    /// `nodes * input_len` weights; node `i` at `weights[i*len..(i+1)*len]`. Node `i`'s
    /// parent is `i / lattice.size()`, its local index `i % lattice.size()`.
    pub(crate) weights: Vec<f64>,
}

impl Level {
    pub(crate) fn input_len(&self) -> usize {
        self.spec.input.len()
    }

    pub(crate) fn weight(&self, node: usize) -> &[f64] {
        let len = self.input_len();
        &self.weights[node * len..(node + 1) * len]
    }
}

/// A Kohonen map nested to any depth: a lattice whose every node holds a lattice, whose every
/// node holds a lattice, and so on. Depth 1 is a plain SOM.
///
/// Nodes of level `k` are numbered `parent * size_k + local`, so the leaves (the nodes of the
/// last level) have stable indices `0..leaf_count()` that other crates can use for per-leaf
/// outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct NestedSom {
    /// Dimension of the input vectors.
    pub(crate) input_dim: usize,
    /// Levels top first; at least one, at most [`MAX_DEPTH`].
    pub(crate) levels: Vec<Level>,
    /// Neighbourhood weights below this are skipped in adaptation (0: exact).
    pub(crate) cutoff: f64,
}

/// The winner of a level-by-level search.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Winner {
    /// Local index of the winning unit in its lattice, per level.
    path: [u32; MAX_DEPTH],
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

/// The nodes of one level that take part in an update, with their neighbourhood products, as
/// two parallel arrays (nodes increasing).
#[derive(Clone, Debug, Default)]
pub struct NodeWeights {
    nodes: Vec<u32>,
    weights: Vec<f64>,
    /// Whether `nodes` is every node of the level, `0..n` (exact mode).
    dense: bool,
}

impl NodeWeights {
    /// Explicit node weights (for driving per-leaf outputs without a map).
    ///
    /// # Panics
    /// If the arrays differ in length.
    #[track_caller]
    #[must_use]
    pub fn sparse(nodes: Vec<u32>, weights: Vec<f64>) -> Self {
        assert_eq!(nodes.len(), weights.len(), "one weight per node");
        Self { nodes, weights, dense: false }
    }

    /// Weights of every node `0..weights.len()` (the exact update's form).
    #[must_use]
    pub fn dense(weights: Vec<f64>) -> Self {
        Self { nodes: (0..weights.len() as u32).collect(), weights, dense: true }
    }

    /// Node indices, increasing.
    #[must_use]
    pub fn nodes(&self) -> &[u32] {
        &self.nodes
    }

    /// Neighbourhood products, parallel to [`NodeWeights::nodes`].
    #[must_use]
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Whether every node of the level takes part (then `nodes()[i] == i`).
    #[must_use]
    pub fn is_dense(&self) -> bool {
        self.dense
    }

    /// Number of nodes taking part.
    #[must_use]
    pub fn len(&self) -> usize {
        self.weights.len()
    }

    /// Whether no node takes part.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.weights.is_empty()
    }

    /// `(node, weight)` pairs.
    pub fn iter(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.nodes.iter().zip(&self.weights).map(|(&n, &w)| (n as usize, w))
    }
}

/// Scratch space for one adaptation step: the learning rates, the neighbourhood factors of each
/// level and the nodes that take part. Made once by [`NestedSom::neighbourhood`];
/// [`NestedSom::prepare`] refills it without allocating.
#[derive(Clone, Debug)]
pub struct Neighbourhood {
    rates: Vec<f64>,
    weight_factors: Vec<Vec<f64>>,
    output_factors: Vec<Vec<f64>>,
    /// Per-axis Gaussian tables of the weight neighbourhoods, per level.
    weight_tables: Vec<Vec<f64>>,
    /// Per-axis Gaussian tables of the output neighbourhoods, per level.
    output_tables: Vec<Vec<f64>>,
    /// Per level: the nodes and the products of the weight neighbourhoods of each and its
    /// ancestors.
    weight_active: Vec<NodeWeights>,
    /// Per level: the same for the output neighbourhoods.
    output_active: Vec<NodeWeights>,
}

impl Neighbourhood {
    /// The leaves that take part in the output update and their weights
    /// `prod_k h'_k(r_k, s_k)` (eq. 12.11), in increasing leaf order. With no cut-off this is
    /// every leaf.
    #[must_use]
    pub fn outputs(&self) -> &NodeWeights {
        self.output_active.last().expect("a map has at least one level")
    }

    /// The nodes of `level` that take part in the weight update, with their neighbourhood
    /// products.
    #[must_use]
    pub fn weights(&self, level: usize) -> &NodeWeights {
        &self.weight_active[level]
    }

    /// The learning rate of each level at the prepared step.
    #[must_use]
    pub fn rates(&self) -> &[f64] {
        &self.rates
    }
}

impl NestedSom {
    /// A map of the described hierarchy with all weights zero (see [`NestedSom::init_uniform`]
    /// and [`NestedSom::init_from_samples`]).
    ///
    /// # Errors
    /// The spec's first problem (see [`HierarchySpec::validate`]).
    pub fn new(spec: &HierarchySpec) -> Result<Self, SpecError> {
        spec.validate()?;
        let mut nodes = 1;
        let levels = spec
            .levels
            .iter()
            .map(|level| {
                let lattice = Lattice::new(&level.shape);
                nodes *= lattice.size();
                Level { spec: level.clone(), lattice, nodes, weights: vec![0.0; nodes * level.input.len()] }
            })
            .collect();
        Ok(Self { input_dim: spec.input_dim, levels, cutoff: 0.0 })
    }

    /// The hierarchy's description.
    #[must_use]
    pub fn spec(&self) -> HierarchySpec {
        HierarchySpec {
            input_dim: self.input_dim,
            levels: self.levels.iter().map(|l| l.spec.clone()).collect(),
        }
    }

    /// Dimension of the input vectors.
    #[must_use]
    pub fn input_dim(&self) -> usize {
        self.input_dim
    }

    /// Number of levels.
    #[must_use]
    pub fn depth(&self) -> usize {
        self.levels.len()
    }

    /// Number of leaves (nodes of the last level).
    #[must_use]
    pub fn leaf_count(&self) -> usize {
        self.levels.last().map_or(0, |l| l.nodes)
    }

    /// Number of nodes at `level` in the whole hierarchy.
    #[must_use]
    pub fn node_count(&self, level: usize) -> usize {
        self.levels[level].nodes
    }

    /// Total number of nodes of all levels (what a search of every level would touch).
    #[must_use]
    pub fn total_nodes(&self) -> usize {
        self.levels.iter().map(|l| l.nodes).sum()
    }

    /// The lattice of `level`.
    #[must_use]
    pub fn lattice(&self, level: usize) -> &Lattice {
        &self.levels[level].lattice
    }

    /// All weights of `level`, node-major (`node_count(level) * input_len` values).
    #[must_use]
    pub fn level_weights(&self, level: usize) -> &[f64] {
        &self.levels[level].weights
    }

    /// The weights of node `node` at `level` (in that level's input slice).
    #[must_use]
    pub fn weight(&self, level: usize, node: usize) -> &[f64] {
        self.levels[level].weight(node)
    }

    /// The cut-off: neighbourhood weights below it are skipped (0, the default, is exact).
    #[must_use]
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// Sets the cut-off (see [`NestedSom::cutoff`]).
    ///
    /// # Errors
    /// If `cutoff` is not finite or not in `[0, 1)`.
    pub fn set_cutoff(&mut self, cutoff: f64) -> Result<(), SpecError> {
        if !(cutoff.is_finite() && (0.0..1.0).contains(&cutoff)) {
            return Err(SpecError::new("cutoff", format!("{cutoff} must be in [0, 1)")));
        }
        self.cutoff = cutoff;
        Ok(())
    }

    /// Sets every weight component uniformly at random in `[low, high)`, the same box for every
    /// level's input slice (`low` and `high` have `input_dim` components).
    ///
    /// # Panics
    /// If `low` or `high` do not have `input_dim` components.
    #[track_caller]
    pub fn init_uniform<R: Rng + ?Sized>(&mut self, low: &[f64], high: &[f64], rng: &mut R) {
        assert_eq!(low.len(), self.input_dim, "low has the wrong dimension");
        assert_eq!(high.len(), self.input_dim, "high has the wrong dimension");
        for level in &mut self.levels {
            let range = level.spec.input.clone();
            for w in level.weights.chunks_exact_mut(range.len()) {
                for (wi, k) in w.iter_mut().zip(range.clone()) {
                    *wi = low[k] + (high[k] - low[k]) * rng.random::<f64>();
                }
            }
        }
    }

    /// Sets every node's weights to its level's slice of a sample drawn at random from
    /// `samples` (each `input_dim` long).
    ///
    /// # Panics
    /// If `samples` is empty or a sample has the wrong dimension.
    #[track_caller]
    pub fn init_from_samples<R: Rng + ?Sized>(&mut self, samples: &[Vec<f64>], rng: &mut R) {
        assert!(!samples.is_empty(), "no samples to initialise from");
        for level in &mut self.levels {
            let range = level.spec.input.clone();
            for w in level.weights.chunks_exact_mut(range.len()) {
                let s = &samples[rng.random_range(0..samples.len())];
                assert_eq!(s.len(), self.input_dim, "sample has the wrong dimension");
                w.copy_from_slice(&s[range.clone()]);
            }
        }
    }

    /// Sets every weight component of `level` uniformly at random in `[low, high)`.
    ///
    /// # Panics
    /// If `level` is out of range.
    #[track_caller]
    pub fn init_level_uniform<R: Rng + ?Sized>(&mut self, level: usize, low: f64, high: f64, rng: &mut R) {
        for w in &mut self.levels[level].weights {
            *w = low + (high - low) * rng.random::<f64>();
        }
    }

    /// Sets the weights of every node of `level` to the level's slice of a fresh sample from
    /// `sample` (which writes one `input_dim`-long input into its argument).
    ///
    /// # Panics
    /// If `level` is out of range.
    #[track_caller]
    pub fn init_level_with<R: Rng + ?Sized>(
        &mut self,
        level: usize,
        rng: &mut R,
        mut sample: impl FnMut(&mut R, &mut [f64]),
    ) {
        let mut buf = vec![0.0; self.input_dim];
        let l = &mut self.levels[level];
        let range = l.spec.input.clone();
        for w in l.weights.chunks_exact_mut(range.len()) {
            sample(rng, &mut buf);
            w.copy_from_slice(&buf[range.clone()]);
        }
    }

    /// Sets the weights of node `node` at `level`.
    ///
    /// # Panics
    /// If `weight` is not as long as the level's input slice.
    #[track_caller]
    pub fn set_weight(&mut self, level: usize, node: usize, weight: &[f64]) {
        let l = &mut self.levels[level];
        let len = l.input_len();
        assert_eq!(weight.len(), len, "weight has the wrong dimension");
        l.weights[node * len..(node + 1) * len].copy_from_slice(weight);
    }

    /// Writes the full prototype of `leaf` into `out` (`input_dim` long): each level's slice
    /// holds the weights of the leaf's ancestor at that level (for the chapter-12 map,
    /// `w~_sq = (w_s, z_sq)`). Components no level sees are left as they are.
    ///
    /// # Panics
    /// If `out` does not have `input_dim` components or `leaf` is out of range.
    #[track_caller]
    pub fn prototype_into(&self, leaf: usize, out: &mut [f64]) {
        assert_eq!(out.len(), self.input_dim, "output has the wrong dimension");
        let mut node = leaf;
        for level in self.levels.iter().rev() {
            out[level.spec.input.clone()].copy_from_slice(level.weight(node));
            node /= level.lattice.size();
        }
    }

    /// Euclidean distance from the input's slice at `level` to the weights of `node` there
    /// (for the quantisation error of a winner).
    ///
    /// # Panics
    /// If `x` does not have `input_dim` components or `node` is out of range.
    #[track_caller]
    #[must_use]
    pub fn distance(&self, level: usize, node: usize, x: &[f64]) -> f64 {
        assert_eq!(x.len(), self.input_dim, "input has the wrong dimension");
        let l = &self.levels[level];
        distance2(&x[l.spec.input.clone()], l.weight(node)).sqrt()
    }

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

    /// Scratch space for [`NestedSom::prepare`] and [`NestedSom::adapt`], allocated once.
    #[must_use]
    pub fn neighbourhood(&self) -> Neighbourhood {
        let sizes: Vec<usize> = self.levels.iter().map(|l| l.lattice.size()).collect();
        let alloc = |n: &[usize]| n.iter().map(|&n| vec![0.0; n]).collect::<Vec<_>>();
        let active = || {
            self.levels
                .iter()
                .map(|l| NodeWeights {
                    nodes: Vec::with_capacity(l.nodes),
                    weights: Vec::with_capacity(l.nodes),
                    dense: false,
                })
                .collect::<Vec<_>>()
        };
        Neighbourhood {
            rates: vec![0.0; self.levels.len()],
            weight_factors: alloc(&sizes),
            output_factors: alloc(&sizes),
            weight_tables: self.levels.iter().map(|l| vec![0.0; l.lattice.table_len()]).collect(),
            output_tables: self.levels.iter().map(|l| vec![0.0; l.lattice.table_len()]).collect(),
            weight_active: active(),
            output_active: active(),
        }
    }

    /// Fills `nb` for the step at `progress = t / t_max` with winner `winner`: each level's
    /// learning rate, and for every node the product of its own and its ancestors' Gaussian
    /// neighbourhoods `exp(-|r - s|^2 / (2 width^2))`, for the weights and for the outputs.
    /// Does not allocate.
    ///
    /// # Panics
    /// If `nb` was made for a map of another shape.
    #[track_caller]
    pub fn prepare(&self, winner: &Winner, progress: f64, nb: &mut Neighbourhood) {
        assert_eq!(nb.rates.len(), self.levels.len(), "neighbourhood made for another map");
        for (k, level) in self.levels.iter().enumerate() {
            let s = winner.path[k] as usize;
            nb.rates[k] = level.spec.rate.value(progress);
            let lattice = &level.lattice;
            lattice.axis_tables(s, level.spec.width.value(progress), &mut nb.weight_tables[k]);
            lattice.axis_tables(s, level.spec.output_width.value(progress), &mut nb.output_tables[k]);
            if self.cutoff == 0.0 {
                lattice.products_into(&nb.weight_tables[k], &mut nb.weight_factors[k]);
                lattice.products_into(&nb.output_tables[k], &mut nb.output_factors[k]);
            }
        }
        if self.cutoff == 0.0 {
            fill_dense(&self.levels, &nb.weight_factors, &mut nb.weight_active);
            fill_dense(&self.levels, &nb.output_factors, &mut nb.output_active);
        } else {
            fill_sparse(&self.levels, &nb.weight_tables, self.cutoff, &mut nb.weight_active);
            fill_sparse(&self.levels, &nb.output_tables, self.cutoff, &mut nb.output_active);
        }
    }

    /// One adaptation step generalising eqs. (12.4)-(12.6): every node's weights move toward
    /// its slice of `x` by its level's rate times the product of the neighbourhoods of its own
    /// level and all levels above. `nb` must have been filled by [`NestedSom::prepare`].
    /// Does not allocate.
    ///
    /// # Panics
    /// If `x` does not have `input_dim` components.
    #[track_caller]
    pub fn adapt(&mut self, x: &[f64], nb: &Neighbourhood) {
        assert_eq!(x.len(), self.input_dim, "input has the wrong dimension");
        for (k, level) in self.levels.iter_mut().enumerate() {
            let xs = &x[level.spec.input.clone()];
            let active = &nb.weight_active[k];
            let rate = nb.rates[k];
            match xs.len() {
                2 => blend::<2>(&mut level.weights, xs, active, rate),
                3 => blend::<3>(&mut level.weights, xs, active, rate),
                4 => blend::<4>(&mut level.weights, xs, active, rate),
                8 => blend::<8>(&mut level.weights, xs, active, rate),
                _ => blend_any(&mut level.weights, xs, active, rate),
            }
        }
    }

    /// Winner search, [`NestedSom::prepare`] and [`NestedSom::adapt`] in one call.
    pub fn train_step(&mut self, x: &[f64], progress: f64, nb: &mut Neighbourhood) -> Winner {
        let w = self.winner(x);
        self.prepare(&w, progress, nb);
        self.adapt(x, nb);
        w
    }

    /// The output neighbourhood weight of `leaf` for the winner `winner` at `progress`,
    /// computed directly (the product over levels of `h'_k`); [`Neighbourhood::outputs`] gives
    /// all of them at once.
    #[must_use]
    pub fn output_weight(&self, winner: &Winner, leaf: usize, progress: f64) -> f64 {
        let mut node = leaf;
        let mut weight = 1.0;
        for (k, level) in self.levels.iter().enumerate().rev() {
            let size = level.lattice.size();
            let width = level.spec.output_width.value(progress);
            let d2 = level.lattice.distance2(node % size, winner.path[k] as usize);
            weight *= (-d2 / (2.0 * width * width)).exp();
            node /= size;
        }
        weight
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
    // Two units per round, with independent chains, then a branch-free choice.
    let weights = &level.weights[range.start * L..range.end * L];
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

/// `w += rate h (x - w)` for the active nodes, weights of fixed length `L`.
fn blend<const L: usize>(weights: &mut [f64], x: &[f64], active: &NodeWeights, rate: f64) {
    let x: &[f64; L] = x.try_into().expect("slice of the level's input length");
    if active.dense {
        for (w, &h) in weights.chunks_exact_mut(L).zip(&active.weights) {
            let c = rate * h;
            for (wi, xi) in w.iter_mut().zip(x) {
                *wi += c * (xi - *wi);
            }
        }
    } else {
        for (&node, &h) in active.nodes.iter().zip(&active.weights) {
            let node = node as usize;
            let w = &mut weights[node * L..(node + 1) * L];
            let c = rate * h;
            for (wi, xi) in w.iter_mut().zip(x) {
                *wi += c * (xi - *wi);
            }
        }
    }
}

fn blend_any(weights: &mut [f64], x: &[f64], active: &NodeWeights, rate: f64) {
    let len = x.len();
    for (&node, &h) in active.nodes.iter().zip(&active.weights) {
        let node = node as usize;
        let w = &mut weights[node * len..(node + 1) * len];
        let c = rate * h;
        for (wi, xi) in w.iter_mut().zip(x) {
            *wi += c * (xi - *wi);
        }
    }
}

/// Fills every node's neighbourhood product, level by level (exact mode): level `k`'s are the
/// outer product of level `k-1`'s and this level's factors.
fn fill_dense(levels: &[Level], factors: &[Vec<f64>], active: &mut [NodeWeights]) {
    for (k, level) in levels.iter().enumerate() {
        let (above, rest) = active.split_at_mut(k);
        let current = &mut rest[0];
        let f = &factors[k];
        if !current.dense {
            current.nodes.clear();
            current.nodes.extend(0..level.nodes as u32);
            current.dense = true;
        }
        current.weights.clear();
        if k == 0 {
            current.weights.extend_from_slice(f);
        } else {
            for &h in &above[k - 1].weights {
                current.weights.extend(f.iter().map(|&fl| crate::lattice::flush(h * fl)));
            }
        }
    }
}

/// Fills, level by level, the nodes whose neighbourhood product is at least `cutoff`, from the
/// per-axis tables. A subtree whose root falls below the cut-off is skipped whole, and so is
/// every part of a lattice whose partial product along the axes does: the factors are at most
/// 1, so the products below are smaller still.
fn fill_sparse(levels: &[Level], tables: &[Vec<f64>], cutoff: f64, active: &mut [NodeWeights]) {
    for (k, level) in levels.iter().enumerate() {
        let size = level.lattice.size();
        let (above, rest) = active.split_at_mut(k);
        let current = &mut rest[0];
        current.dense = false;
        current.nodes.clear();
        current.weights.clear();
        let t = &tables[k];
        if k == 0 {
            level.lattice.push_pruned(t, 1.0, cutoff, 0, &mut current.nodes, &mut current.weights);
        } else {
            for (&parent, &h) in above[k - 1].nodes.iter().zip(&above[k - 1].weights) {
                level.lattice.push_pruned(
                    t,
                    h,
                    cutoff,
                    parent as usize * size,
                    &mut current.nodes,
                    &mut current.weights,
                );
            }
        }
    }
}
