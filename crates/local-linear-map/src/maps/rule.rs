//! The estimate (12.10) and its settings, the targets of the update (12.11), the storage
//! precision, and the error of maps built from parts that do not fit.

use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector};
use serde::{Deserialize, Serialize};

use crate::Dims;

/// How the outputs and matrices are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Precision {
    /// 64-bit floats (the default; the book's results are reproduced with it).
    #[default]
    F64,
    /// 32-bit floats: the update moves half the bytes; each value carries about 7 digits.
    F32,
}

/// The improved estimates `phi*`, `A*` of the winning leaf's output (eq. 12.10); `a` is `None`
/// when the observed change was too small to divide by.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate<I: Dim, O: Dim>
where
    DefaultAllocator: Dims<I, O>,
{
    /// `phi*`.
    pub phi: OVector<f64, O>,
    /// `A*`, or `None` if the matrix is not to be learned this step.
    pub a: Option<OMatrix<f64, O, I>>,
}

impl<const I: usize, const O: usize> Copy for Estimate<nalgebra::Const<I>, nalgebra::Const<O>> {}

/// Settings of the estimate (12.10): `delta1` and the guard on `|dv|`; and the targets
/// toward which (12.11) moves the neighbours' outputs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearningRule {
    /// Step width `delta1` of the output estimate; the optimal value is 1.
    pub delta1: f64,
    /// The matrix is not learned when `|dv|^2` is below this (`delta2 = 1/|dv|^2` would blow up).
    pub min_dv_norm2: f64,
    /// Added to `|dv|^2` in the denominator of the matrices' update, `delta2 = 1 / (|dv|^2 +
    /// dv_damping)`: a move that barely changes the signal (at a joint limit, near a singular
    /// posture) then changes the matrix little instead of enormously. 0, the book's, by default.
    pub dv_damping: f64,
    /// The outputs' targets in (12.11).
    pub neighbour_targets: NeighbourTargets,
}

impl Default for LearningRule {
    fn default() -> Self {
        Self { delta1: 1.0, min_dv_norm2: 1e-14, dv_damping: 0.0, neighbour_targets: NeighbourTargets::Plain }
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

/// A problem with the parts of a [`LocalLinearMaps`](crate::LocalLinearMaps).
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
