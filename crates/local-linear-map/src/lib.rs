#![doc = include_str!("../README.md")]

mod config;
mod dims;
mod error;
mod jacobian;
mod kernel;
mod learner;
mod maps;
mod plant;
mod state;

pub use config::{
    ControllerConfig, ControllerParams, LevelInit, LevelParams, MAX_DV_DAMPING, MAX_EXPLORATION, MAX_INITIAL,
    NetworkParams,
};
pub use dims::Dims;
pub use error::{ConfigError, InitError, TrialError};
pub use jacobian::signal_jacobian;
pub use kernel::Kernel;
pub use learner::{BACKTRACK_HALVINGS, CorrectionGain, INIT_DRAWS, Learner, Trial};
pub use maps::{Estimate, LearningRule, LocalLinearMaps, NeighbourTargets, PartsError, Precision};
pub use plant::Plant;
pub use state::{LearnerState, ScheduleRestart};

// The versions of the types in this crate's signatures, for callers that want no other
// dependency: `local_linear_map::nalgebra::{SVector, U8, Dyn}`, `local_linear_map::rand::Rng`.
pub use {nalgebra, rand};
