//! The hierarchical adaptation rule, eqs. (12.4)-(12.6) generalised to any depth: the
//! neighbourhood products of every level (dense, or sparse above a cut-off) and the weight
//! update, in scratch space allocated once.

use crate::som::Level;
use crate::{NestedSom, Schedule, Winner};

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
        self.prepare_split(winner, progress, progress, nb);
    }

    /// As [`NestedSom::prepare`], with the weights' schedules (rates and widths) at
    /// `weight_progress` and the output widths at `output_progress` (a learner that restarts
    /// only its output schedules). Does not allocate.
    ///
    /// # Panics
    /// If `nb` was made for another map.
    #[track_caller]
    pub fn prepare_split(
        &self,
        winner: &Winner,
        weight_progress: f64,
        output_progress: f64,
        nb: &mut Neighbourhood,
    ) {
        assert_eq!(nb.rates.len(), self.levels.len(), "neighbourhood made for another map");
        // A schedule the level above has too is not evaluated again (an exponential one costs
        // a `powf`; chapter 12's levels share their rates and output widths).
        let mut above: Option<[(Schedule, f64); 3]> = None;
        for (k, level) in self.levels.iter().enumerate() {
            let s = winner.path[k] as usize;
            let value = |i: usize, schedule: &Schedule, progress: f64| match above {
                Some(above) if above[i].0 == *schedule => above[i].1,
                _ => schedule.value(progress),
            };
            let spec = &level.spec;
            let values = [
                (spec.rate, value(0, &spec.rate, weight_progress)),
                (spec.width, value(1, &spec.width, weight_progress)),
                (spec.output_width, value(2, &spec.output_width, output_progress)),
            ];
            above = Some(values);
            nb.rates[k] = values[0].1;
            let lattice = &level.lattice;
            lattice.axis_tables(s, values[1].1, &mut nb.weight_tables[k]);
            lattice.axis_tables(s, values[2].1, &mut nb.output_tables[k]);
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

/// `w += rate h (x - w)` for the active nodes, weights of fixed length `L`.
fn blend<const L: usize>(weights: &mut [f64], x: &[f64], active: &NodeWeights, rate: f64) {
    let x: &[f64; L] = x.try_into().expect("slice of the level's input length");
    if active.dense {
        crate::wide::blend_dense(weights, x, &active.weights, rate);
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
        // Every node has a weight: the array keeps its length from step to step.
        current.weights.resize(level.nodes, 0.0);
        if k == 0 {
            current.weights.copy_from_slice(f);
        } else {
            crate::wide::outer(&mut current.weights, &above[k - 1].weights, f);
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
