#![doc = include_str!("../README.md")]

mod checkpoint;
pub mod collision;
mod config;
mod learner;
mod plant;
mod run;
mod strategy;
mod world;

pub use checkpoint::{CHECKPOINT_VERSION, Checkpoint, LearnerState, RngState};
pub use config::{
    ConfigError, EvaluationConfig, ExperimentConfig, FiguresConfig, GraspConfig, LearnerConfig, LevelConfig,
    LevelInit, LoadError, NetworkConfig, Task, Training,
};
pub use learner::{Learner, TrialError, TrialOutcome};
pub use plant::{GripperPlant, Plant, PostureError, WristPlant};
pub use run::{
    Control, Evaluation, Event, GraspResult, Outcome, RunOptions, RunReport, Snapshot, evaluate, resume, run,
    run_with_options, test_set,
};
pub use strategy::{Approach, GraspOutcome, GraspStats, gain, grasp, grasp_stats};
pub use world::{Cylinder, CylinderSpec, Workspace, World, WorldConfig, random_unit_vector, standard_normal};
