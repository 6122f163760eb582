#![doc = include_str!("../README.md")]
//!
//! # Conventions
//!
//! Units are metres and radians. `z` points up. The arm turns about the vertical axis through
//! the shoulder (joint `theta1`); `theta2` is the upper arm's elevation above the horizontal,
//! `theta3` the elbow angle relative to the upper arm, so the forearm's elevation is
//! `theta2 + theta3`. The frame of the outer segment is `n1` along the forearm,
//! `n2 = (-sin theta1, cos theta1, 0)` (the direction of the horizontal joint axes) and
//! `n3 = n1 x n2`. The gripper axis is `a = cos(beta1) n1 + sin(beta1) n3` and its normal is
//! eq. (12.1): `n = -sin(beta1)cos(beta2) n1 - sin(beta2) n2 + cos(beta1)cos(beta2) n3`.
//!
//! [`PlanarChain`] lives in the `x`-`y` plane with its base at the origin and angle 0 along `+y`.
//! [`SerialChain`] keeps the frames of its URDF: everything is in the base link's frame.

mod arm;
mod capsule;
mod chain;
mod error;
mod geometry;
mod planar;
mod planar_chain;
mod segment;
mod urdf;
mod wrist_arm;

pub use arm::{Arm, Joints, Pose};
pub use capsule::{ArmPart, Capsule, GripperCapsules, segment_distance};
pub use chain::error::{ChainError, MAX_ABS};
pub use chain::{JointKind, MAX_DOF, MAX_URDF_BYTES, MAX_XML_DEPTH, SerialChain};
pub use error::{GeometryError, IkError};
pub use geometry::{GripperGeometry, LinkGeometry};
pub use planar_chain::{PlanarChain, PlanarChainSpec};
pub use segment::Segment;
pub use wrist_arm::{WristArm, WristJoints, WristPose};

/// Wraps an angle into `(-pi, pi]`.
#[must_use]
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut a = angle.rem_euclid(TAU);
    if a > PI {
        a -= TAU;
    }
    a
}
