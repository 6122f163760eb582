#![doc = include_str!("../README.md")]

mod config;
mod learner;
mod plant;
mod run;
mod world;

pub use config::{
    ConfigError, EvaluationConfig, ExperimentConfig, FiguresConfig, LearnerConfig, LevelConfig, LevelInit,
    NetworkConfig, Task,
};
pub use learner::{Learner, TrialError, TrialOutcome};
pub use plant::{GripperPlant, Plant, PostureError, WristPlant};
pub use run::{Evaluation, Event, RunReport, Snapshot, evaluate, run, test_set};
pub use world::{Cylinder, CylinderSpec, Workspace, World, WorldConfig, random_unit_vector, standard_normal};
