//! Integration tests of the experiment crate: short learning runs with asserted error bounds,
//! tests beside training on several threads,
//! the grasp strategy, checkpoints and resuming, the one config check, no allocation in the
//! hot path.

mod adaptation;
#[allow(unsafe_code)] // the counting allocator of the no-allocation test
mod allocation;
mod beside;
mod beyond;
mod corpus;
mod grasping;
mod reaching;
mod reliability;
mod tasks;

use experiment::{Experiment, ExperimentConfig};

/// An experiment file of `configs/`.
pub fn config(name: &str) -> ExperimentConfig {
    let path = format!("{}/../../configs/{name}.ron", env!("CARGO_MANIFEST_DIR"));
    // Read as the command line reads it: a URDF file is taken from the file's folder.
    ExperimentConfig::read(std::path::Path::new(&path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// `config`, checked.
pub fn checked(config: &ExperimentConfig) -> Experiment {
    config.clone().check().unwrap_or_else(|e| panic!("{e}"))
}
