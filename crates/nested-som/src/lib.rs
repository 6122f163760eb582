#![doc = include_str!("../README.md")]

mod lattice;
mod measures;
mod persist;
mod schedule;
mod som;
mod spec;

pub use lattice::Lattice;
pub use measures::LevelQuality;
pub use persist::{FORMAT_VERSION, SavedNestedSom};
pub use schedule::Schedule;
pub use som::{Neighbourhood, NestedSom, NodeWeights, Winner};
pub use spec::{HierarchySpec, LevelSpec, MAX_DEPTH, SpecError};
