//! Integration tests of the grasp crate: collisions and the measured trial.

mod collision;
