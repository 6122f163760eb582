//! Integration tests of the grasp crate: reaching, collisions and the grasp strategy.

#[allow(unsafe_code)] // the counting allocator of the no-allocation test
mod allocation;
mod collision;
mod reaching;
mod reliability;
mod strategy;

use grasp::ExperimentConfig;

/// An experiment file of `configs/`.
pub fn config(name: &str) -> ExperimentConfig {
    let path = format!("{}/../../configs/{name}.ron", env!("CARGO_MANIFEST_DIR"));
    ron::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap_or_else(|e| panic!("{path}: {e}"))
}
