//! The local linear maps themselves: one output and one matrix per leaf, the gross move
//! (12.8), the corrective move (12.9), the estimate (12.10) and its propagation (12.11).

use nalgebra::{SMatrix, SVector};
use nested_som::NodeWeights;

use crate::kernel::{Kernel, Value, adapt_dense, blend, mat_vec};
use serde::{Deserialize, Serialize};

/// One output vector and one Jacobian-like matrix per leaf of a map.
///
/// Leaf `i` stores `phi_i` (an `OUT`-vector, the output at the leaf's prototype) and `A_i` (an
/// `OUT x IN` matrix that interpolates linearly around the prototype), in two contiguous
/// arrays indexed by the leaf indices of [`nested_som::NestedSom`], stored in f64 or, with
/// [`Precision::F32`], in f32 (half the bytes the update moves; moves and estimates are still
/// computed in f64).
#[derive(Clone, Debug)]
pub struct LocalLinearMaps<const IN: usize, const OUT: usize> {
    /// The per-leaf arrays, of one length.
    store: Store<IN, OUT>,
    /// Whether a value may be `-0.0`. The dense update skips a leaf whose coefficient is zero
    /// only when no value is: `v + 0 (t - v)` is `v` for every other value, but turns `-0.0`
    /// into `+0.0`. The update never makes a `-0.0` of another value (a sum is `-0.0` only if
    /// both its terms are), so a flag found false when the values are made stays false.
    negative_zero: bool,
}

impl<const IN: usize, const OUT: usize> PartialEq for LocalLinearMaps<IN, OUT> {
    /// Equal values (the flag follows from them, or is kept on the safe side).
    fn eq(&self, other: &Self) -> bool {
        self.store == other.store
    }
}

/// How the outputs and matrices are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Precision {
    /// 64-bit floats (the default; the book's results are reproduced with it).
    #[default]
    F64,
    /// 32-bit floats: the update moves half the bytes; each value carries about 7 digits.
    F32,
}

/// The per-leaf arrays in their precision; `phi` and `a` of one length.
#[derive(Clone, Debug, PartialEq)]
enum Store<const IN: usize, const OUT: usize> {
    F64 { phi: Vec<SVector<f64, OUT>>, a: Vec<SMatrix<f64, OUT, IN>> },
    F32 { phi: Vec<SVector<f32, OUT>>, a: Vec<SMatrix<f32, OUT, IN>> },
}

/// The improved estimates `phi*`, `A*` of the winning leaf's output (eq. 12.10); `a` is `None`
/// when the observed change was too small to divide by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate<const IN: usize, const OUT: usize> {
    /// `phi*`.
    pub phi: SVector<f64, OUT>,
    /// `A*`, or `None` if the matrix is not to be learned this step.
    pub a: Option<SMatrix<f64, OUT, IN>>,
}

/// Settings of the estimate (12.10): `delta1` and the guard on `|dv|`; and the targets
/// toward which (12.11) moves the neighbours' outputs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearningRule {
    /// Step width `delta1` of the output estimate; the optimal value is 1.
    pub delta1: f64,
    /// The matrix is not learned when `|dv|^2` is below this (`delta2 = 1/|dv|^2` would blow up).
    pub min_dv_norm2: f64,
    /// The outputs' targets in (12.11).
    pub neighbour_targets: NeighbourTargets,
}

impl Default for LearningRule {
    fn default() -> Self {
        Self { delta1: 1.0, min_dv_norm2: 1e-14, neighbour_targets: NeighbourTargets::Plain }
    }
}

/// Toward what (12.11) moves a neighbour's output `phi_r`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum NeighbourTargets {
    /// The book's: every neighbour toward the winner's estimate `phi*`.
    #[default]
    Plain,
    /// Each neighbour toward the estimate carried to its own prototype by the estimated
    /// linear map, `phi* + A* (w~_r - w~_s)` (`w~` the prototypes after this step's map
    /// update, `s` the winner); the matrices' target stays `A*`. A neighbour then learns the
    /// output it should have, not the winner's.
    Shifted,
}

/// A problem with the parts of a [`LocalLinearMaps`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PartsError {
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for PartsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for PartsError {}

impl<const IN: usize, const OUT: usize> LocalLinearMaps<IN, OUT> {
    /// `leaves` maps, leaf `i` initialised to `init(i)`, stored in f64.
    pub fn new(
        leaves: usize,
        mut init: impl FnMut(usize) -> (SVector<f64, OUT>, SMatrix<f64, OUT, IN>),
    ) -> Self {
        let (phi, a) = (0..leaves).map(&mut init).unzip();
        Self::with_store(Store::F64 { phi, a })
    }

    /// Maps holding `store`, whose values are looked at for `-0.0`.
    fn with_store(store: Store<IN, OUT>) -> Self {
        let negative_zero = match &store {
            Store::F64 { phi, a } => holds_negative_zero(phi, a),
            Store::F32 { phi, a } => holds_negative_zero(phi, a),
        };
        Self { store, negative_zero }
    }

    /// Maps from their per-leaf parts, stored in f64.
    ///
    /// # Errors
    /// If the arrays differ in length or hold a value that is not finite.
    pub fn from_parts(
        phi: Vec<SVector<f64, OUT>>,
        a: Vec<SMatrix<f64, OUT, IN>>,
    ) -> Result<Self, PartsError> {
        if phi.len() != a.len() {
            return Err(PartsError { message: format!("{} outputs but {} matrices", phi.len(), a.len()) });
        }
        if let Some(i) = phi.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
            return Err(PartsError { message: format!("output of leaf {i} is not finite") });
        }
        if let Some(i) = a.iter().position(|m| !m.iter().all(|v| v.is_finite())) {
            return Err(PartsError { message: format!("matrix of leaf {i} is not finite") });
        }
        Ok(Self::with_store(Store::F64 { phi, a }))
    }

    /// The same maps stored in `precision` (to f32: each value rounded to nearest; to f64:
    /// exact).
    #[must_use]
    pub fn with_precision(self, precision: Precision) -> Self {
        let store = match (self.store, precision) {
            (Store::F64 { phi, a }, Precision::F32) => Store::F32 {
                phi: phi.iter().map(|p| p.cast::<f32>()).collect(),
                a: a.iter().map(|m| m.cast::<f32>()).collect(),
            },
            (Store::F32 { phi, a }, Precision::F64) => Store::F64 {
                phi: phi.iter().map(|p| p.cast::<f64>()).collect(),
                a: a.iter().map(|m| m.cast::<f64>()).collect(),
            },
            (store, _) => return Self { store, ..self },
        };
        Self::with_store(store)
    }

    /// How the maps are stored.
    #[must_use]
    pub fn precision(&self) -> Precision {
        match self.store {
            Store::F64 { .. } => Precision::F64,
            Store::F32 { .. } => Precision::F32,
        }
    }

    /// Number of leaves.
    #[must_use]
    pub fn len(&self) -> usize {
        match &self.store {
            Store::F64 { phi, .. } => phi.len(),
            Store::F32 { phi, .. } => phi.len(),
        }
    }

    /// Whether there are no leaves.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Output `phi` of `leaf`.
    ///
    /// # Panics
    /// If `leaf` is out of range.
    #[must_use]
    pub fn phi(&self, leaf: usize) -> SVector<f64, OUT> {
        match &self.store {
            Store::F64 { phi, .. } => phi[leaf],
            Store::F32 { phi, .. } => phi[leaf].cast(),
        }
    }

    /// Matrix `A` of `leaf`.
    ///
    /// # Panics
    /// If `leaf` is out of range.
    #[must_use]
    pub fn matrix(&self, leaf: usize) -> SMatrix<f64, OUT, IN> {
        match &self.store {
            Store::F64 { a, .. } => a[leaf],
            Store::F32 { a, .. } => a[leaf].cast(),
        }
    }

    /// Every leaf's output and matrix, leaf order.
    pub fn iter(&self) -> impl Iterator<Item = (SVector<f64, OUT>, SMatrix<f64, OUT, IN>)> + '_ {
        (0..self.len()).map(|leaf| (self.phi(leaf), self.matrix(leaf)))
    }

    /// The gross move (12.8): `phi_i = phi + A (target - prototype)`, with `prototype` the
    /// leaf's position `w~` in input space.
    #[must_use]
    pub fn gross_move(
        &self,
        leaf: usize,
        target: &SVector<f64, IN>,
        prototype: &SVector<f64, IN>,
    ) -> SVector<f64, OUT> {
        self.phi(leaf) + self.times(leaf, &(target - prototype))
    }

    /// `A v` of `leaf`, read in place (f32 values widened exactly, as by
    /// [`LocalLinearMaps::matrix`]), with nalgebra's roundings (see [`mat_vec`]).
    #[inline]
    fn times(&self, leaf: usize, v: &SVector<f64, IN>) -> SVector<f64, OUT> {
        match &self.store {
            Store::F64 { a, .. } => mat_vec(&a[leaf], v),
            Store::F32 { a, .. } => mat_vec(&a[leaf], v),
        }
    }

    /// The corrective move (12.9), `dphi = gain A (target - observed)`; the book's (12.9) has
    /// `gain = 1`, the grasp strategy's (12.12) `gain = gamma`. Repeatable any number of times.
    #[must_use]
    pub fn correction(
        &self,
        leaf: usize,
        target: &SVector<f64, IN>,
        observed: &SVector<f64, IN>,
        gain: f64,
    ) -> SVector<f64, OUT> {
        gain * self.times(leaf, &(target - observed))
    }

    /// The improved estimates (12.10), in the rank-one form:
    /// `phi* = phi + delta1 A (target - v_i)` and `A* = A + (dphi - A dv) dv^T / |dv|^2`, with
    /// `v_i` the signal observed after the gross move, `dphi` the corrective move made and `dv`
    /// the change of signal it caused. `A*` is `None` when `|dv|^2 < min_dv_norm2` or the
    /// result is not finite.
    #[must_use]
    pub fn estimate(
        &self,
        leaf: usize,
        target: &SVector<f64, IN>,
        v_initial: &SVector<f64, IN>,
        dphi: &SVector<f64, OUT>,
        dv: &SVector<f64, IN>,
        rule: &LearningRule,
    ) -> Estimate<IN, OUT> {
        let a = &self.matrix(leaf);
        let phi = self.phi(leaf) + rule.delta1 * (a * (target - v_initial));
        let norm2 = dv.norm_squared();
        let a_star = if norm2 >= rule.min_dv_norm2 && norm2.is_finite() {
            let m = a + (dphi - a * dv) * dv.transpose() / norm2;
            m.iter().all(|v| v.is_finite()).then_some(m)
        } else {
            None
        };
        Estimate { phi, a: a_star }
    }

    /// Moves the outputs of the leaves in `outputs` toward the estimate (12.11):
    /// `phi_r += rate h_r (phi* - phi_r)`, `A_r += rate h_r (A* - A_r)`, `h_r` the leaf's
    /// output neighbourhood weight (from [`nested_som::Neighbourhood::outputs`]). Does not
    /// allocate. A non-finite estimate is ignored.
    ///
    /// # Panics
    /// If a leaf of `outputs` is out of range.
    pub fn adapt(&mut self, estimate: &Estimate<IN, OUT>, outputs: &NodeWeights, rate: f64) {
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
        estimate: &Estimate<IN, OUT>,
        outputs: &NodeWeights,
        rate: f64,
    ) {
        if !estimate.phi.iter().all(|v| v.is_finite()) {
            return;
        }
        let skip_zero = !self.negative_zero;
        match &mut self.store {
            Store::F64 { phi, a } => {
                update(kernel, skip_zero, phi, a, &estimate.phi, estimate.a.as_ref(), outputs, rate)
            }
            Store::F32 { phi, a } => {
                let (phi_star, a_star) = (estimate.phi.cast::<f32>(), estimate.a.map(|m| m.cast::<f32>()));
                update(kernel, skip_zero, phi, a, &phi_star, a_star.as_ref(), outputs, rate);
            }
        }
    }
}

/// Whether an output or matrix value is `-0.0`.
fn holds_negative_zero<T: Value, const IN: usize, const OUT: usize>(
    phi: &[SVector<T, OUT>],
    a: &[SMatrix<T, OUT, IN>],
) -> bool {
    let negative_zero = |v: &T| *v == T::ZERO && v.to_f64().is_sign_negative();
    phi.iter().any(|p| p.iter().any(negative_zero)) || a.iter().any(|m| m.iter().any(negative_zero))
}

/// The update (12.11) of the leaves in `outputs` toward `phi_star` and `a_star`, in the
/// arrays' own precision: dense through the vector kernels (which pass over the leaves whose
/// coefficient is zero if `skip_zero`), sparse leaf by leaf.
#[allow(clippy::too_many_arguments)]
fn update<T: Value, const IN: usize, const OUT: usize>(
    kernel: Kernel,
    skip_zero: bool,
    phi: &mut [SVector<T, OUT>],
    a: &mut [SMatrix<T, OUT, IN>],
    phi_star: &SVector<T, OUT>,
    a_star: Option<&SMatrix<T, OUT, IN>>,
    outputs: &NodeWeights,
    rate: f64,
) {
    if outputs.is_dense() {
        assert!(outputs.len() <= phi.len(), "more output weights than leaves");
        adapt_dense(kernel, skip_zero, phi, a, outputs.weights(), phi_star, a_star, rate);
    } else {
        for (leaf, h) in outputs.iter() {
            let c = T::coefficient(rate * h);
            blend(phi[leaf].as_mut_slice(), phi_star.as_slice(), c);
            if let Some(a_star) = a_star {
                blend(a[leaf].as_mut_slice(), a_star.as_slice(), c);
            }
        }
    }
}

mod shifted;

#[cfg(test)]
mod tests;
