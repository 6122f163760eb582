#![doc = include_str!("../README.md")]

mod config;
mod error;
mod jacobian;
mod learner;
mod maps;
mod plant;
mod state;

pub use config::{ControllerConfig, ControllerParams, LevelInit, LevelParams, NetworkParams};
pub use error::{ConfigError, InitError, TrialError};
pub use jacobian::signal_jacobian;
pub use learner::{INIT_DRAWS, Learner, Trial};
pub use maps::{Estimate, LearningRule, LocalLinearMaps, PartsError};
pub use plant::Plant;
pub use state::LearnerState;
