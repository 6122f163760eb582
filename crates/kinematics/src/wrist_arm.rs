//! The 3-DOF arm without gripper of chapter 11: the end effector is the wrist.

use nalgebra::{Matrix3, Point3, Vector3};

use crate::planar::{base_angle, radial_frame, two_link};
use crate::{GeometryError, IkError, LinkGeometry};

/// Joint angles `(theta1, theta2, theta3)` of the arm without gripper.
pub type WristJoints = Vector3<f64>;

/// Forward kinematics of the arm without gripper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WristPose {
    /// The shoulder (fixed).
    pub shoulder: Point3<f64>,
    /// The elbow.
    pub elbow: Point3<f64>,
    /// The wrist, which is the end effector.
    pub wrist: Point3<f64>,
}

/// The arm of chapter 11: the same base, shoulder and elbow as [`crate::Arm`], with the end
/// effector at the wrist.
///
/// # Inverse kinematics branch
/// `theta1 = atan2` of the target's horizontal offset from the shoulder, elbow up
/// (`theta3` in `[-pi, 0]`), angles in `(-pi, pi]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WristArm {
    /// Validated in [`WristArm::new`].
    links: LinkGeometry,
}

impl WristArm {
    /// An arm of the given dimensions.
    ///
    /// # Errors
    /// The first dimension that is not finite or out of range.
    pub fn new(links: LinkGeometry) -> Result<Self, GeometryError> {
        links.validate()?;
        Ok(Self { links })
    }

    /// The links' dimensions.
    #[must_use]
    pub const fn links(&self) -> &LinkGeometry {
        &self.links
    }

    /// Forward kinematics of the posture `theta`.
    #[must_use]
    pub fn forward(&self, theta: &WristJoints) -> WristPose {
        let (r, _) = radial_frame(theta[0]);
        let elevation = |angle: f64| {
            let (s, c) = angle.sin_cos();
            c * r + s * Vector3::z()
        };
        let shoulder = self.links.shoulder;
        let elbow = shoulder + self.links.upper_arm * elevation(theta[1]);
        let wrist = elbow + self.links.forearm * elevation(theta[1] + theta[2]);
        WristPose { shoulder, elbow, wrist }
    }

    /// Inverse kinematics: the posture on the documented branch (see [`WristArm`]) that puts the
    /// wrist at `target`.
    ///
    /// # Errors
    /// [`IkError::NotFinite`], [`IkError::OnVerticalAxis`] or [`IkError::Unreachable`].
    pub fn inverse(&self, target: &Point3<f64>) -> Result<WristJoints, IkError> {
        if !target.coords.iter().all(|v| v.is_finite()) {
            return Err(IkError::NotFinite);
        }
        let theta1 = base_angle(&self.links, target)?;
        let (r, _) = radial_frame(theta1);
        let (theta2, theta3) = two_link(&self.links, &r, target)?;
        Ok(WristJoints::new(theta1, theta2, theta3))
    }

    /// Whether `theta` lies on the branch that [`WristArm::inverse`] returns.
    #[must_use]
    pub fn is_canonical(&self, theta: &WristJoints) -> bool {
        use std::f64::consts::PI;
        let (r, _) = radial_frame(theta[0]);
        theta.iter().all(|&v| v > -PI && v <= PI)
            && theta[2] <= 0.0
            && (self.forward(theta).wrist - self.links.shoulder).dot(&r) > 0.0
    }

    /// The analytic Jacobian of the wrist position with respect to the three joint angles.
    #[must_use]
    pub fn jacobian(&self, theta: &WristJoints) -> Matrix3<f64> {
        let (r, t) = radial_frame(theta[0]);
        let z = Vector3::z();
        let (s2, c2) = theta[1].sin_cos();
        let (sa, ca) = (theta[1] + theta[2]).sin_cos();
        let (l1, l2) = (self.links.upper_arm, self.links.forearm);
        let d_forearm = l2 * (-sa * r + ca * z);
        Matrix3::from_columns(&[(l1 * c2 + l2 * ca) * t, l1 * (-s2 * r + c2 * z) + d_forearm, d_forearm])
    }

    /// The arm as a URDF document.
    #[must_use]
    pub fn to_urdf(&self, name: &str) -> String {
        crate::urdf::arm_urdf(name, &self.links, None)
    }
}
