//! The learned state of a [`crate::Learner`], for checkpoints and saved results: the map, the
//! per-leaf outputs and matrices, and the step. Schedules and rules are not part of it: they
//! come from the [`crate::ControllerConfig`] it is restored with.

use nested_som::NestedSom;
use serde::{Deserialize, Serialize};

/// The learned state of a learner: the nested map, the per-leaf outputs and matrices
/// (leaf-major, each matrix column-major), and the training steps taken.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerState {
    /// The nested map.
    pub som: NestedSom,
    /// `leaves * OUT` output values.
    pub phi: Vec<f64>,
    /// `leaves * OUT * IN` matrix entries.
    pub matrices: Vec<f64>,
    /// Training steps taken.
    pub step: usize,
}
