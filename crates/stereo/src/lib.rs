#![doc = include_str!("../README.md")]
//!
//! # Conventions
//!
//! A camera's frame has `z` along the line of sight, `x = unit(z x up)` and `y = x x z`; the
//! image point of a world point with camera coordinates `(Xc, Yc, Zc)` is
//! `f (Xc / Zc, Yc / Zc)`. A point with `Zc` at or below [`MIN_DEPTH`] is behind the camera and
//! gives an error value, never a NaN.

mod camera;
mod error;
mod rig;
mod special_end;

pub use camera::{Camera, CameraSpec, MIN_DEPTH, Orientation};
pub use error::{CameraError, ObservationError};
pub use rig::{Observation, StereoRig};
pub use special_end::{END_FEATURES, EndFeatures, EndRule, EndScore, FitError, FitSettings, MIN_FIT_SAMPLES};
