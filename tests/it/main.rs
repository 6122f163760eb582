//! Workspace-level integration tests: properties that span several crates.

mod signals;
mod tidy;
mod urdf;
