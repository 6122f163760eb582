#![doc = include_str!("../README.md")]

mod check;
mod checkpoint;
mod config;
mod evaluate;
pub mod limits;
mod load;
mod run;
mod saved;
mod train;

pub use check::{Controller, Experiment};
pub use checkpoint::{
    CHECKPOINT_VERSION, CheckedCheckpoint, Checkpoint, RngState, Seal, StoredOptions, fnv1a,
};
pub use config::{EvaluationConfig, ExperimentConfig, FiguresConfig, LearnerConfig, Task, Training};
pub use evaluate::{CorrectionsError, Evaluation, corrections_errors, evaluate, test_set};
pub use load::LoadError;
pub use local_linear_map::{ConfigError, LearnerState, LevelInit, LevelParams, NetworkParams};
pub use run::{
    AGREEMENT_AXES, Control, Event, GraspResult, Outcome, RunError, RunOptions, RunReport, Snapshot,
    SpecialEndReport, resume, run, run_with_options, special_end,
};
pub use saved::{SAVED_LEARNER_VERSION, SavedLearner, TaskLearner};
pub use train::MAX_UNSEEN_IN_A_ROW;
