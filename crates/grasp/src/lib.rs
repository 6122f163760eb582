#![doc = include_str!("../README.md")]

pub mod collision;
mod grasp_config;
mod plant;
mod strategy;
mod trial;
mod world;

pub use grasp_config::{GraspConfig, GraspStrategy, MIN_PATH_RESOLUTION};
pub use local_linear_map::ConfigError;
pub use plant::{GripperPlant, PostureError, WorldPlant, WristPlant};
pub use strategy::{Approach, GraspOutcome, GraspStats, gain, grasp, grasp_stats, grasp_stats_until};
pub use trial::{TrialError, TrialOutcome, measured_trial};
pub use world::{Cylinder, CylinderSpec, MAX_NOISE_SHARE, Workspace, World, WorldConfig, random_unit_vector};
