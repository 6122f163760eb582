//! The local linear maps themselves: one output and one matrix per leaf, the gross move
//! (12.8), the corrective move (12.9), the estimate (12.10) and its propagation (12.11).

use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1};
use nested_som::NodeWeights;

use crate::Dims;
use crate::kernel::{Kernel, Value, adapt_dense, blend, mat_vec};

/// One output vector and one Jacobian-like matrix per leaf of a map.
///
/// Leaf `i` stores `phi_i` (an `O`-vector, the output at the leaf's prototype) and `A_i` (an
/// `O x I` matrix that interpolates linearly around the prototype), in two contiguous
/// arrays indexed by the leaf indices of [`nested_som::NestedSom`] (every leaf's values one
/// after the other, each matrix column-major: for `Dyn` as for `Const` dimensions one
/// allocation an array, not one a leaf), stored in f64 or, with
/// [`Precision::F32`], in f32 (half the bytes the update moves; moves and estimates are still
/// computed in f64).
#[derive(Clone, Debug)]
pub struct LocalLinearMaps<I: Dim, O: Dim> {
    /// The signal dimension.
    inputs: I,
    /// The number of joints.
    joints: O,
    /// The number of leaves: `store` holds `leaves * O` outputs and `leaves * O * I` matrix
    /// entries.
    leaves: usize,
    /// The per-leaf arrays.
    store: Store,
    /// Whether a value may be `-0.0`. The dense update skips a leaf whose coefficient is zero
    /// only when no value is: `v + 0 (t - v)` is `v` for every other value, but turns `-0.0`
    /// into `+0.0`. The update never makes a `-0.0` of another value (a sum is `-0.0` only if
    /// both its terms are), so a flag found false when the values are made stays false.
    negative_zero: bool,
}

impl<I: Dim, O: Dim> PartialEq for LocalLinearMaps<I, O> {
    /// Equal values (the flag follows from them, or is kept on the safe side).
    fn eq(&self, other: &Self) -> bool {
        self.inputs == other.inputs && self.joints == other.joints && self.store == other.store
    }
}

/// The per-leaf arrays in their precision: every leaf's outputs, then (in `a`) every leaf's
/// matrix, leaf after leaf.
#[derive(Clone, Debug, PartialEq)]
enum Store {
    F64 { phi: Vec<f64>, a: Vec<f64> },
    F32 { phi: Vec<f32>, a: Vec<f32> },
}

impl<I: Dim, O: Dim> LocalLinearMaps<I, O>
where
    DefaultAllocator: Dims<I, O>,
{
    /// `leaves` maps of `inputs` signal components and `joints` joints (`Const` for fixed
    /// sizes, `Dyn::from_usize(n)`... for run-time ones), leaf `i` initialised to `init(i)`,
    /// stored in f64.
    ///
    /// # Panics
    /// If `init` returns an output or matrix of other dimensions.
    #[track_caller]
    pub fn new(
        inputs: I,
        joints: O,
        leaves: usize,
        mut init: impl FnMut(usize) -> (OVector<f64, O>, OMatrix<f64, O, I>),
    ) -> Self {
        Self::from_fn(inputs, joints, leaves, |leaf, phi, a| {
            let (p, m) = init(leaf);
            assert_eq!(p.shape(), (phi.len(), 1), "leaf {leaf}'s output");
            assert_eq!(m.shape(), (joints.value(), inputs.value()), "leaf {leaf}'s matrix");
            phi.copy_from_slice(p.as_slice());
            a.copy_from_slice(m.as_slice());
        })
    }

    /// `leaves` maps, leaf `i`'s output and matrix (column-major) written by
    /// `init(i, phi, a)` into zeros, stored in f64; leaf after leaf, so a closure that draws
    /// random values draws them in that order.
    pub(crate) fn from_fn(
        inputs: I,
        joints: O,
        leaves: usize,
        mut init: impl FnMut(usize, &mut [f64], &mut [f64]),
    ) -> Self {
        let (np, na) = (joints.value(), joints.value() * inputs.value());
        let (mut phi, mut a) = (vec![0.0; leaves * np], vec![0.0; leaves * na]);
        for leaf in 0..leaves {
            init(leaf, &mut phi[leaf * np..(leaf + 1) * np], &mut a[leaf * na..(leaf + 1) * na]);
        }
        Self::with_store(inputs, joints, leaves, Store::F64 { phi, a })
    }

    /// Maps holding `store`, whose values are looked at for `-0.0`.
    fn with_store(inputs: I, joints: O, leaves: usize, store: Store) -> Self {
        let negative_zero = match &store {
            Store::F64 { phi, a } => holds_negative_zero(phi, a),
            Store::F32 { phi, a } => holds_negative_zero(phi, a),
        };
        Self { inputs, joints, leaves, store, negative_zero }
    }

    /// Maps from their flat arrays, stored in f64: `phi` every leaf's `O` outputs, leaf after
    /// leaf, and `matrices` every leaf's `O x I` matrix (column-major), the layout of
    /// [`crate::LearnerState`].
    ///
    /// # Errors
    /// If the arrays' lengths are not those of one number of leaves, or they hold a value
    /// that is not finite.
    pub fn from_parts(inputs: I, joints: O, phi: Vec<f64>, matrices: Vec<f64>) -> Result<Self, PartsError> {
        let (np, na) = (joints.value(), joints.value() * inputs.value());
        let leaves = phi.len().checked_div(np).unwrap_or(0);
        if phi.len() != leaves * np || matrices.len() != leaves * na {
            return Err(PartsError {
                message: format!(
                    "{} outputs and {} matrix entries are not those of leaves of {np} joints and {} inputs",
                    phi.len(),
                    matrices.len(),
                    inputs.value()
                ),
            });
        }
        if let Some(i) = phi.iter().position(|v| !v.is_finite()) {
            return Err(PartsError { message: format!("output of leaf {} is not finite", i / np) });
        }
        if let Some(i) = matrices.iter().position(|v| !v.is_finite()) {
            return Err(PartsError { message: format!("matrix of leaf {} is not finite", i / na) });
        }
        Ok(Self::with_store(inputs, joints, leaves, Store::F64 { phi, a: matrices }))
    }

    /// The same maps stored in `precision` (to f32: each value rounded to nearest; to f64:
    /// exact).
    #[must_use]
    pub fn with_precision(self, precision: Precision) -> Self {
        #[allow(clippy::cast_possible_truncation)]
        let store = match (self.store, precision) {
            (Store::F64 { phi, a }, Precision::F32) => Store::F32 {
                phi: phi.iter().map(|&v| v as f32).collect(),
                a: a.iter().map(|&v| v as f32).collect(),
            },
            (Store::F32 { phi, a }, Precision::F64) => Store::F64 {
                phi: phi.iter().map(|&v| f64::from(v)).collect(),
                a: a.iter().map(|&v| f64::from(v)).collect(),
            },
            (store, _) => return Self { store, ..self },
        };
        Self::with_store(self.inputs, self.joints, self.leaves, store)
    }

    /// How the maps are stored.
    #[must_use]
    pub fn precision(&self) -> Precision {
        match self.store {
            Store::F64 { .. } => Precision::F64,
            Store::F32 { .. } => Precision::F32,
        }
    }

    /// The signal dimension `I`.
    #[must_use]
    pub fn inputs(&self) -> I {
        self.inputs
    }

    /// The number of joints `O`.
    #[must_use]
    pub fn joints(&self) -> O {
        self.joints
    }

    /// Number of leaves.
    #[must_use]
    pub fn len(&self) -> usize {
        self.leaves
    }

    /// Whether there are no leaves.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every leaf's outputs, then every leaf's matrix (column-major), in f64: the layout of
    /// [`crate::LearnerState`].
    #[must_use]
    pub fn to_flat(&self) -> (Vec<f64>, Vec<f64>) {
        match &self.store {
            Store::F64 { phi, a } => (phi.clone(), a.clone()),
            Store::F32 { phi, a } => {
                (phi.iter().map(|&v| f64::from(v)).collect(), a.iter().map(|&v| f64::from(v)).collect())
            }
        }
    }

    /// Output `phi` of `leaf`.
    ///
    /// # Panics
    /// If `leaf` is out of range.
    #[must_use]
    pub fn phi(&self, leaf: usize) -> OVector<f64, O> {
        assert!(leaf < self.leaves, "leaf {leaf} of {}", self.leaves);
        let np = self.joints.value();
        let range = leaf * np..(leaf + 1) * np;
        match &self.store {
            Store::F64 { phi, .. } => OVector::from_column_slice_generic(self.joints, U1, &phi[range]),
            Store::F32 { phi, .. } => {
                OVector::from_iterator_generic(self.joints, U1, phi[range].iter().map(|&v| f64::from(v)))
            }
        }
    }

    /// Matrix `A` of `leaf`.
    ///
    /// # Panics
    /// If `leaf` is out of range.
    #[must_use]
    pub fn matrix(&self, leaf: usize) -> OMatrix<f64, O, I> {
        assert!(leaf < self.leaves, "leaf {leaf} of {}", self.leaves);
        let na = self.joints.value() * self.inputs.value();
        let range = leaf * na..(leaf + 1) * na;
        match &self.store {
            Store::F64 { a, .. } => OMatrix::from_column_slice_generic(self.joints, self.inputs, &a[range]),
            Store::F32 { a, .. } => OMatrix::from_iterator_generic(
                self.joints,
                self.inputs,
                a[range].iter().map(|&v| f64::from(v)),
            ),
        }
    }

    /// Every leaf's output and matrix, leaf order.
    pub fn iter(&self) -> impl Iterator<Item = (OVector<f64, O>, OMatrix<f64, O, I>)> + '_ {
        (0..self.len()).map(|leaf| (self.phi(leaf), self.matrix(leaf)))
    }

    /// The gross move (12.8): `phi_i = phi + A (target - prototype)`, with `prototype` the
    /// leaf's position `w~` in input space.
    #[must_use]
    pub fn gross_move(
        &self,
        leaf: usize,
        target: &OVector<f64, I>,
        prototype: &OVector<f64, I>,
    ) -> OVector<f64, O> {
        self.phi(leaf) + self.times(leaf, &(target - prototype))
    }

    /// `A v` of `leaf`, read in place (f32 values widened exactly, as by
    /// [`LocalLinearMaps::matrix`]), with nalgebra's roundings (see [`mat_vec`]).
    #[inline]
    pub(crate) fn times(&self, leaf: usize, v: &OVector<f64, I>) -> OVector<f64, O> {
        let na = self.joints.value() * self.inputs.value();
        match &self.store {
            Store::F64 { a, .. } => mat_vec(&a[leaf * na..(leaf + 1) * na], v, self.joints),
            Store::F32 { a, .. } => mat_vec(&a[leaf * na..(leaf + 1) * na], v, self.joints),
        }
    }

    /// The corrective move (12.9), `dphi = gain A (target - observed)`; the book's (12.9) has
    /// `gain = 1`, the grasp strategy's (12.12) `gain = gamma`. Repeatable any number of times.
    #[must_use]
    pub fn correction(
        &self,
        leaf: usize,
        target: &OVector<f64, I>,
        observed: &OVector<f64, I>,
        gain: f64,
    ) -> OVector<f64, O> {
        self.times(leaf, &(target - observed)) * gain
    }

    /// The improved estimates (12.10), in the rank-one form:
    /// `phi* = phi + delta1 A (target - v_i)` and
    /// `A* = A + (dphi - A dv) dv^T / (|dv|^2 + dv_damping)`, with
    /// `v_i` the signal observed after the gross move, `dphi` the corrective move made and `dv`
    /// the change of signal it caused. `A*` is `None` when `|dv|^2 < min_dv_norm2` or the
    /// result is not finite.
    #[must_use]
    pub fn estimate(
        &self,
        leaf: usize,
        target: &OVector<f64, I>,
        v_initial: &OVector<f64, I>,
        dphi: &OVector<f64, O>,
        dv: &OVector<f64, I>,
        rule: &LearningRule,
    ) -> Estimate<I, O> {
        let phi = self.phi(leaf) + self.times(leaf, &(target - v_initial)) * rule.delta1;
        let norm2 = dv.norm_squared();
        let a_star = if norm2 >= rule.min_dv_norm2 && norm2.is_finite() {
            // The entries as nalgebra's `A + (dphi - A dv) dv^T / |dv|^2` computes them:
            // `a_ij + (r_i dv_j) / |dv|^2`, each product and quotient rounded once.
            let denominator = norm2 + rule.dv_damping;
            let r = dphi - self.times(leaf, dv);
            let mut m = self.matrix(leaf);
            for (j, &dvj) in dv.iter().enumerate() {
                for (mij, &ri) in m.column_mut(j).iter_mut().zip(r.iter()) {
                    *mij += ri * dvj / denominator;
                }
            }
            m.iter().all(|v| v.is_finite()).then_some(m)
        } else {
            None
        };
        Estimate { phi, a: a_star }
    }

    /// Moves the outputs of the leaves in `outputs` toward the estimate (12.11):
    /// `phi_r += rate h_r (phi* - phi_r)`, `A_r += rate h_r (A* - A_r)`, `h_r` the leaf's
    /// output neighbourhood weight (from [`nested_som::Neighbourhood::outputs`]). Does not
    /// allocate (in f64 storage). A non-finite estimate is ignored.
    ///
    /// # Panics
    /// If a leaf of `outputs` is out of range.
    pub fn adapt(&mut self, estimate: &Estimate<I, O>, outputs: &NodeWeights, rate: f64) {
        self.adapt_with(Kernel::active(), estimate, outputs, rate);
    }

    /// As [`LocalLinearMaps::adapt`], the dense update with `kernel` (the portable one if the
    /// CPU lacks it): every kernel gives the same bits; for benchmarks and tests.
    ///
    /// # Panics
    /// If a leaf of `outputs` is out of range.
    pub fn adapt_with(
        &mut self,
        kernel: Kernel,
        estimate: &Estimate<I, O>,
        outputs: &NodeWeights,
        rate: f64,
    ) {
        if !estimate.phi.iter().all(|v| v.is_finite()) {
            return;
        }
        let skip_zero = !self.negative_zero;
        let dims = (self.inputs, self.joints);
        match &mut self.store {
            Store::F64 { phi, a } => update(
                kernel,
                dims,
                skip_zero,
                (phi, a),
                (estimate.phi.as_slice(), estimate.a.as_ref().map(|m| m.as_slice())),
                outputs,
                rate,
            ),
            Store::F32 { phi, a } => {
                // Rounded to nearest, as `cast::<f32>()` does.
                #[allow(clippy::cast_possible_truncation)]
                let to_f32 = |v: f64| v as f32;
                let (phi_star, a_star) =
                    (estimate.phi.map(to_f32), estimate.a.as_ref().map(|m| m.map(to_f32)));
                let stars = (phi_star.as_slice(), a_star.as_ref().map(|m| m.as_slice()));
                update(kernel, dims, skip_zero, (phi, a), stars, outputs, rate);
            }
        }
    }
}

/// Whether an output or matrix value is `-0.0`.
fn holds_negative_zero<T: Value>(phi: &[T], a: &[T]) -> bool {
    let negative_zero = |v: &T| *v == T::ZERO && v.to_f64().is_sign_negative();
    phi.iter().any(negative_zero) || a.iter().any(negative_zero)
}

/// The update (12.11) of the leaves in `outputs` toward `phi_star` and `a_star`, in the
/// arrays' own precision: dense through the vector kernels (which pass over the leaves whose
/// coefficient is zero if `skip_zero`), sparse leaf by leaf.
fn update<T: Value, I: Dim, O: Dim>(
    kernel: Kernel,
    dims: (I, O),
    skip_zero: bool,
    (phi, a): (&mut [T], &mut [T]),
    (phi_star, a_star): (&[T], Option<&[T]>),
    outputs: &NodeWeights,
    rate: f64,
) {
    let (np, na) = (dims.1.value(), dims.1.value() * dims.0.value());
    if outputs.is_dense() {
        assert!(outputs.len() * np <= phi.len(), "more output weights than leaves");
        adapt_dense(kernel, dims, skip_zero, phi, a, outputs.weights(), phi_star, a_star, rate);
    } else {
        for (leaf, h) in outputs.iter() {
            let c = T::coefficient(rate * h);
            blend(&mut phi[leaf * np..(leaf + 1) * np], phi_star, c);
            if let Some(a_star) = a_star {
                blend(&mut a[leaf * na..(leaf + 1) * na], a_star, c);
            }
        }
    }
}

mod rule;
mod shifted;

pub use rule::{Estimate, LearningRule, NeighbourTargets, PartsError, Precision};

#[cfg(test)]
mod tests;
