//! The update (12.11) with [`NeighbourTargets::Shifted`](super::NeighbourTargets::Shifted):
//! each neighbour toward the estimate carried to its own prototype.

use nalgebra::{DefaultAllocator, Dim, OVector, U1};
use nested_som::NodeWeights;

use super::{Estimate, LocalLinearMaps, Store};
use crate::Dims;
use crate::kernel::{Value, blend, mat_vec};

impl<I: Dim, O: Dim> LocalLinearMaps<I, O>
where
    DefaultAllocator: Dims<I, O>,
{
    /// As [`LocalLinearMaps::adapt`] with
    /// [`NeighbourTargets::Shifted`](super::NeighbourTargets::Shifted): leaf `r` moves its
    /// output toward `phi* + A_s (w~_r - w~_s)`, `A_s` the estimate's matrix (the winner's own
    /// if none was estimated), `w~_s` the winner's prototype `winner_prototype` and `w~_r`
    /// leaf `r`'s, written by `prototype(r, out)`. Does not allocate for `Const` dimensions.
    ///
    /// # Panics
    /// If a leaf of `outputs` is out of range.
    pub fn adapt_shifted(
        &mut self,
        estimate: &Estimate<I, O>,
        winner: usize,
        winner_prototype: &OVector<f64, I>,
        outputs: &NodeWeights,
        rate: f64,
        mut prototype: impl FnMut(usize, &mut [f64]),
    ) {
        if !estimate.phi.iter().all(|v| v.is_finite()) {
            return;
        }
        let a_shift = estimate.a.clone().unwrap_or_else(|| self.matrix(winner));
        let mut w = OVector::<f64, I>::zeros_generic(self.inputs, U1);
        let args = Shifted {
            dims: (self.inputs, self.joints),
            estimate,
            a_shift: a_shift.as_slice(),
            winner_prototype,
            outputs,
            rate,
        };
        match &mut self.store {
            Store::F64 { phi, a } => shifted(phi, a, &args, &mut w, &mut prototype),
            Store::F32 { phi, a } => shifted(phi, a, &args, &mut w, &mut prototype),
        }
    }
}

/// The dimensions, the estimate, the matrix carrying it to a neighbour's prototype
/// (column-major), the winner's prototype, the output neighbourhood and the rate of a shifted
/// update.
struct Shifted<'a, I: Dim, O: Dim>
where
    DefaultAllocator: Dims<I, O>,
{
    dims: (I, O),
    estimate: &'a Estimate<I, O>,
    a_shift: &'a [f64],
    winner_prototype: &'a OVector<f64, I>,
    outputs: &'a NodeWeights,
    rate: f64,
}

/// The shifted update in the arrays' own precision (targets computed in f64, then stored).
fn shifted<T: Value, I: Dim, O: Dim>(
    phi: &mut [T],
    a: &mut [T],
    args: &Shifted<'_, I, O>,
    w: &mut OVector<f64, I>,
    prototype: &mut impl FnMut(usize, &mut [f64]),
) where
    DefaultAllocator: Dims<I, O>,
{
    let (inputs, joints) = args.dims;
    let (np, na) = (joints.value(), joints.value() * inputs.value());
    let a_star = args.estimate.a.as_ref().map(|m| m.map(T::from_f64));
    for (leaf, h) in args.outputs.iter() {
        let c = T::coefficient(args.rate * h);
        if c == T::ZERO {
            continue;
        }
        prototype(leaf, w.as_mut_slice());
        let target = (&args.estimate.phi + mat_vec(args.a_shift, &(&*w - args.winner_prototype), joints))
            .map(T::from_f64);
        blend(&mut phi[leaf * np..(leaf + 1) * np], target.as_slice(), c);
        if let Some(a_star) = &a_star {
            blend(&mut a[leaf * na..(leaf + 1) * na], a_star.as_slice(), c);
        }
    }
}
