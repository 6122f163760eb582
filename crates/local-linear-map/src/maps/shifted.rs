//! The update (12.11) with [`NeighbourTargets::Shifted`](super::NeighbourTargets::Shifted):
//! each neighbour toward the estimate carried to its own prototype.

use nalgebra::{SMatrix, SVector};
use nested_som::NodeWeights;

use super::{Estimate, LocalLinearMaps, Store};
use crate::kernel::{Value, blend};

impl<const IN: usize, const OUT: usize> LocalLinearMaps<IN, OUT> {
    /// As [`LocalLinearMaps::adapt`] with
    /// [`NeighbourTargets::Shifted`](super::NeighbourTargets::Shifted): leaf `r` moves its
    /// output toward `phi* + A_s (w~_r - w~_s)`, `A_s` the estimate's matrix (the winner's own
    /// if none was estimated), `w~_s` the winner's prototype `winner_prototype` and `w~_r`
    /// leaf `r`'s, written by `prototype(r, out)`. Does not allocate.
    ///
    /// # Panics
    /// If a leaf of `outputs` is out of range.
    pub fn adapt_shifted(
        &mut self,
        estimate: &Estimate<IN, OUT>,
        winner: usize,
        winner_prototype: &SVector<f64, IN>,
        outputs: &NodeWeights,
        rate: f64,
        mut prototype: impl FnMut(usize, &mut [f64]),
    ) {
        if !estimate.phi.iter().all(|v| v.is_finite()) {
            return;
        }
        let a_shift = estimate.a.unwrap_or_else(|| self.matrix(winner));
        let mut w = SVector::<f64, IN>::zeros();
        let args = (estimate, &a_shift, winner_prototype, outputs, rate);
        match &mut self.store {
            Store::F64 { phi, a } => shifted(phi, a, args, &mut w, &mut prototype),
            Store::F32 { phi, a } => shifted(phi, a, args, &mut w, &mut prototype),
        }
    }
}

/// The estimate, the matrix carrying it to a neighbour's prototype, the winner's prototype, the
/// output neighbourhood and the rate of a shifted update.
type ShiftedArgs<'a, const IN: usize, const OUT: usize> =
    (&'a Estimate<IN, OUT>, &'a SMatrix<f64, OUT, IN>, &'a SVector<f64, IN>, &'a NodeWeights, f64);

/// The shifted update in the arrays' own precision (targets computed in f64, then stored).
fn shifted<T: Value, const IN: usize, const OUT: usize>(
    phi: &mut [SVector<T, OUT>],
    a: &mut [SMatrix<T, OUT, IN>],
    (estimate, a_shift, winner_prototype, outputs, rate): ShiftedArgs<'_, IN, OUT>,
    w: &mut SVector<f64, IN>,
    prototype: &mut impl FnMut(usize, &mut [f64]),
) {
    let a_star = estimate.a.map(|m| m.map(T::from_f64));
    for (leaf, h) in outputs.iter() {
        let c = T::coefficient(rate * h);
        if c == T::ZERO {
            continue;
        }
        prototype(leaf, w.as_mut_slice());
        let target = (estimate.phi + a_shift * (*w - winner_prototype)).map(T::from_f64);
        blend(phi[leaf].as_mut_slice(), target.as_slice(), c);
        if let Some(a_star) = &a_star {
            blend(a[leaf].as_mut_slice(), a_star.as_slice(), c);
        }
    }
}
