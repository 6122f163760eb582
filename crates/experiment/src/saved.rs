//! A trained learner saved with its experiment, for analysis and for continuing from a learned
//! state: the config and the learned state, in a versioned serde format.

use local_linear_map::{ConfigError, ControllerConfig, Dims, Learner, LearnerState};
use nalgebra::{DefaultAllocator, Dim, Dyn, U3, U4, U5, U8};
use serde::{Deserialize, Serialize};

use crate::{Controller, Experiment, ExperimentConfig};

/// The saved-learner format this crate writes and reads.
pub const SAVED_LEARNER_VERSION: u32 = 1;

/// A trained learner and the experiment it was trained in (what `cargo xtask run` writes as
/// `learner.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedLearner {
    /// Must equal [`SAVED_LEARNER_VERSION`] to load.
    pub format_version: u32,
    /// The experiment.
    pub config: ExperimentConfig,
    /// The learned state.
    pub learner: LearnerState,
}

/// A learner restored with the task's dimensions.
#[derive(Clone, Debug)]
pub enum TaskLearner {
    /// Chapter 11: 4-D signals, 3 joints.
    Wrist(Box<Learner<U4, U3>>),
    /// Chapter 12: 8-D signals, 5 joints.
    Gripper(Box<Learner<U8, U5>>),
    /// A task beyond the book's: dimensions known at run time.
    Dynamic(Box<Learner<Dyn, Dyn>>),
}

impl SavedLearner {
    /// The saved form of a learner trained in `experiment`.
    #[must_use]
    pub fn new(experiment: &Experiment, learner: LearnerState) -> Self {
        Self { format_version: SAVED_LEARNER_VERSION, config: experiment.config().clone(), learner }
    }

    /// Checks the version and the config and restores the learner.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the problem (config fields under `config.`, the state's under
    /// `learner.`).
    pub fn restore(self) -> Result<(Experiment, TaskLearner), ConfigError> {
        if self.format_version != SAVED_LEARNER_VERSION {
            return Err(ConfigError::new(
                "format_version",
                format!("{} is not the supported version {SAVED_LEARNER_VERSION}", self.format_version),
            ));
        }
        // A saved learner is analysed, not run again: any time budget serves.
        let budget = crate::limits::Budget { seconds: f64::INFINITY };
        let experiment = self.config.check_within(budget).map_err(|e| e.under("config"))?;
        fn restore<I: Dim, O: Dim>(
            c: &ControllerConfig<I, O>,
            state: LearnerState,
        ) -> Result<Box<Learner<I, O>>, ConfigError>
        where
            DefaultAllocator: Dims<I, O>,
        {
            Learner::from_state(c, state).map(Box::new).map_err(|e| e.under("learner"))
        }
        let learner = match experiment.controller() {
            Controller::Wrist(c) => TaskLearner::Wrist(restore(c, self.learner)?),
            Controller::Gripper(c) => TaskLearner::Gripper(restore(c, self.learner)?),
            Controller::Dynamic(c) => TaskLearner::Dynamic(restore(c, self.learner)?),
        };
        Ok((experiment, learner))
    }
}
