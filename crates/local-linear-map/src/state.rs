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
    /// Arm moves the training steps made (see [`crate::Learner::moves`]); absent in a state
    /// saved before moves were counted, which is then taken to have made two per step (the
    /// book's gross and corrective move).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moves: Option<u64>,
    /// The schedules' restart in effect, if any (see [`crate::Learner::restart_schedules`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restart: Option<ScheduleRestart>,
}

/// A restart of the schedules: from step `at` on, every schedule runs again from progress
/// `from` to its end over `over` steps (so the learning rates and widths rise to their values at
/// `from` and decay again). For relearning after a change, when the schedules have ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleRestart {
    /// The step at which the restart began.
    pub at: usize,
    /// The progress `t / t_max` the schedules restart from, in `[0, 1]`.
    pub from: f64,
    /// Steps over which they run to their end again (at least 1).
    pub over: usize,
    /// Restart only the output schedules (the output rate and the output neighbourhoods); the
    /// map's weights keep their final rates and widths.
    #[serde(default)]
    pub outputs_only: bool,
}

impl ScheduleRestart {
    /// The schedules' progress at `step`, given the plain progress `base` (`step / t_max`).
    #[must_use]
    pub fn progress(&self, step: usize, base: f64) -> f64 {
        if step < self.at {
            return base;
        }
        let t = (step - self.at) as f64 / self.over.max(1) as f64;
        (self.from + (1.0 - self.from) * t.min(1.0)).min(base)
    }

    /// Whether the restarted schedules have reached their end by `step`.
    #[must_use]
    pub fn done(&self, step: usize) -> bool {
        step >= self.at.saturating_add(self.over)
    }
}
