//! The arm's dimensions: every length and offset is a field, with the default values as
//! the default.

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use crate::GeometryError;

/// Shoulder position and the two links, shared by the arm with and without gripper.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LinkGeometry {
    /// Position of the shoulder; the arm turns about the vertical axis through it.
    /// Default `(0, 0, 0.3)`.
    pub shoulder: Point3<f64>,
    /// Length `l1` of the upper arm, shoulder to elbow. Default 0.5.
    pub upper_arm: f64,
    /// Length `l2` of the forearm, elbow to wrist. Default 0.5.
    pub forearm: f64,
    /// Radius of the upper arm's capsule (collision checks). Default 0.02.
    pub upper_arm_radius: f64,
    /// Radius of the forearm's capsule (collision checks). Default 0.02.
    pub forearm_radius: f64,
}

impl Default for LinkGeometry {
    fn default() -> Self {
        Self {
            shoulder: Point3::new(0.0, 0.0, 0.3),
            upper_arm: 0.5,
            forearm: 0.5,
            upper_arm_radius: 0.02,
            forearm_radius: 0.02,
        }
    }
}

impl LinkGeometry {
    /// Checks that every value is finite, the links are longer than zero and the radii are not
    /// negative.
    ///
    /// # Errors
    /// The first field that fails, with its value.
    pub fn validate(&self) -> Result<(), GeometryError> {
        for (field, value) in [
            ("links.shoulder.x", self.shoulder.x),
            ("links.shoulder.y", self.shoulder.y),
            ("links.shoulder.z", self.shoulder.z),
        ] {
            finite(field, value)?;
        }
        positive("links.upper_arm", self.upper_arm)?;
        positive("links.forearm", self.forearm)?;
        non_negative("links.upper_arm_radius", self.upper_arm_radius)?;
        non_negative("links.forearm_radius", self.forearm_radius)?;
        Ok(())
    }

    /// Smallest distance from shoulder to wrist, `|l1 - l2|`.
    #[must_use]
    pub fn min_reach(&self) -> f64 {
        (self.upper_arm - self.forearm).abs()
    }

    /// Largest distance from shoulder to wrist, `l1 + l2`.
    #[must_use]
    pub fn max_reach(&self) -> f64 {
        self.upper_arm + self.forearm
    }
}

/// The gripper: where its centre and lights sit, and the capsules of its jaws and palm.
///
/// All distances along the gripper axis `a` are measured from the wrist; distances along
/// `b = n x a` (the direction in which the jaws close) from the axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GripperGeometry {
    /// Distance from the wrist to the gripper centre `P` along `a`. Default 0.05.
    pub centre_offset: f64,
    /// Distance of each light from `P` along `+n` and `-n`. Default 0.025.
    pub light_offset: f64,
    /// Where the jaws (and the palm joining them) begin along `a`. Default 0.02.
    pub jaw_start: f64,
    /// Where the jaws end along `a`. Default 0.08.
    pub jaw_end: f64,
    /// Distance of each jaw from the axis along `b`. Default 0.035.
    pub jaw_offset: f64,
    /// Radius of the jaw, palm and stub capsules. Default 0.005.
    pub finger_radius: f64,
}

impl Default for GripperGeometry {
    fn default() -> Self {
        Self {
            centre_offset: 0.05,
            light_offset: 0.025,
            jaw_start: 0.02,
            jaw_end: 0.08,
            jaw_offset: 0.035,
            finger_radius: 0.005,
        }
    }
}

impl GripperGeometry {
    /// Checks that every value is finite, offsets are positive and `jaw_start < jaw_end`.
    ///
    /// # Errors
    /// The first field that fails, with its value.
    pub fn validate(&self) -> Result<(), GeometryError> {
        non_negative("gripper.centre_offset", self.centre_offset)?;
        positive("gripper.light_offset", self.light_offset)?;
        non_negative("gripper.jaw_start", self.jaw_start)?;
        positive("gripper.jaw_end", self.jaw_end)?;
        if self.jaw_end <= self.jaw_start {
            return Err(GeometryError {
                field: "gripper.jaw_end",
                value: self.jaw_end,
                requirement: "greater than gripper.jaw_start",
            });
        }
        positive("gripper.jaw_offset", self.jaw_offset)?;
        non_negative("gripper.finger_radius", self.finger_radius)?;
        Ok(())
    }
}

fn finite(field: &'static str, value: f64) -> Result<(), GeometryError> {
    if value.is_finite() { Ok(()) } else { Err(GeometryError { field, value, requirement: "finite" }) }
}

fn positive(field: &'static str, value: f64) -> Result<(), GeometryError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GeometryError { field, value, requirement: "finite and greater than 0" })
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<(), GeometryError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(GeometryError { field, value, requirement: "finite and not negative" })
    }
}
