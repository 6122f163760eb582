//! Error types of the kinematics crate: invalid geometry and failed inverse kinematics.

use std::fmt;

/// A geometry field that fails its check, with the offending value.
#[derive(Clone, Debug, PartialEq)]
pub struct GeometryError {
    /// Dotted name of the field, e.g. `gripper.jaw_end`.
    pub field: &'static str,
    /// The value found.
    pub value: f64,
    /// What the value must satisfy.
    pub requirement: &'static str,
}

impl fmt::Display for GeometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {} must be {}", self.field, self.value, self.requirement)
    }
}

impl std::error::Error for GeometryError {}

/// Why the closed-form inverse kinematics found no posture.
#[derive(Clone, Debug, PartialEq)]
pub enum IkError {
    /// A component of the target or of the normal is NaN or infinite.
    NotFinite,
    /// The normal vector has (near) zero length and gives no direction.
    ZeroNormal {
        /// Its length.
        norm: f64,
    },
    /// The target lies on the vertical axis through the shoulder, where `theta1` is undefined.
    OnVerticalAxis {
        /// Horizontal distance of the target from the axis.
        horizontal_distance: f64,
    },
    /// The wrist point that the target requires is out of the arm's reach.
    Unreachable {
        /// Distance from shoulder to the required wrist point.
        distance: f64,
        /// Smallest distance the two links can span.
        min: f64,
        /// Largest distance the two links can span.
        max: f64,
    },
    /// The normal is (nearly) parallel to the joint axis `n2`: the gripper axis is undetermined
    /// (cylinder axis horizontal and across the arm's vertical plane).
    Singular {
        /// Sine of the angle between the normal and `n2`.
        sin_angle: f64,
    },
}

impl fmt::Display for IkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite => write!(f, "target or normal is not finite"),
            Self::ZeroNormal { norm } => write!(f, "normal has length {norm:e}, no direction"),
            Self::OnVerticalAxis { horizontal_distance } => write!(
                f,
                "target lies on the vertical axis through the shoulder \
                 (horizontal distance {horizontal_distance:e})"
            ),
            Self::Unreachable { distance, min, max } => write!(
                f,
                "wrist point at distance {distance} from the shoulder is outside the reach [{min}, {max}]"
            ),
            Self::Singular { sin_angle } => write!(
                f,
                "normal is parallel to the joint axis (sin of angle {sin_angle:e}): gripper axis undetermined"
            ),
        }
    }
}

impl std::error::Error for IkError {}
