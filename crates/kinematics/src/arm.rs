//! The 5-DOF arm with gripper: forward kinematics, closed-form inverse, Jacobian of `(P, n)`.

use nalgebra::{Point3, SMatrix, SVector, Vector3};

use crate::planar::{base_angle, radial_frame, two_link};
use crate::{GeometryError, GripperGeometry, IkError, LinkGeometry, wrap_angle};

/// Joint angles `(theta1, theta2, theta3, beta1, beta2)` of the arm with gripper.
pub type Joints = SVector<f64, 5>;

/// Below this `|n2 x n|` the gripper axis is undetermined and inverse kinematics reports
/// [`IkError::Singular`].
const SINGULAR_TOLERANCE: f64 = 1e-9;

/// Everything forward kinematics gives for one posture of the arm with gripper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// The shoulder (fixed).
    pub shoulder: Point3<f64>,
    /// The elbow, end of the upper arm.
    pub elbow: Point3<f64>,
    /// The wrist, end of the forearm, where the gripper is mounted.
    pub wrist: Point3<f64>,
    /// The gripper centre `P`, `wrist + centre_offset * a`.
    pub centre: Point3<f64>,
    /// Unit vector `n1` along the forearm.
    pub n1: Vector3<f64>,
    /// Unit vector `n2 = (-sin theta1, cos theta1, 0)`, the horizontal joint axes' direction.
    pub n2: Vector3<f64>,
    /// Unit vector `n3 = n1 x n2`.
    pub n3: Vector3<f64>,
    /// Unit gripper axis `a = cos(beta1) n1 + sin(beta1) n3`.
    pub axis: Vector3<f64>,
    /// Unit normal `n` of the gripper's flat sides, eq. (12.1); perpendicular to `a`.
    pub normal: Vector3<f64>,
    /// Unit vector `b = n x a`, the direction in which the jaws close.
    pub binormal: Vector3<f64>,
    /// The two lights, at `P + light_offset * n` and `P - light_offset * n`.
    pub lights: [Point3<f64>; 2],
}

impl Pose {
    /// The point slid out from the gripper centre along the gripper axis by `distance`
    /// (positive: in front of the gripper), as in the grasp strategy of section 12.7.
    #[must_use]
    pub fn slid_out(&self, distance: f64) -> Point3<f64> {
        self.centre + distance * self.axis
    }
}

/// The 5-DOF arm with gripper of chapter 12: a turning base, shoulder and elbow joints, and a
/// gripper with a wrist joint (`beta1`, about an axis parallel to the elbow's) and a roll about
/// its own axis (`beta2`).
///
/// # Inverse kinematics branch
/// [`Arm::inverse`] returns the one posture with
/// - `theta1 = atan2` of the target's horizontal offset from the shoulder (the arm faces the
///   target);
/// - the gripper axis `a = +-(n2 x n)/|n2 x n|` with the sign that makes `a.(r - 2 z) >= 0`
///   (`r` the horizontal unit vector towards the target): the gripper points forward and down;
/// - elbow up, `theta3` in `[-pi, 0]`;
/// - every angle wrapped into `(-pi, pi]`.
///
/// [`Arm::is_canonical`] tells whether a joint vector lies on that branch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arm {
    /// Validated in [`Arm::new`].
    links: LinkGeometry,
    /// Validated in [`Arm::new`].
    gripper: GripperGeometry,
}

impl Default for Arm {
    /// The default arm.
    fn default() -> Self {
        Self { links: LinkGeometry::default(), gripper: GripperGeometry::default() }
    }
}

impl Arm {
    /// An arm of the given dimensions.
    ///
    /// # Errors
    /// The first dimension that is not finite or out of range.
    pub fn new(links: LinkGeometry, gripper: GripperGeometry) -> Result<Self, GeometryError> {
        links.validate()?;
        gripper.validate()?;
        Ok(Self { links, gripper })
    }

    /// The links' dimensions.
    #[must_use]
    pub const fn links(&self) -> &LinkGeometry {
        &self.links
    }

    /// The gripper's dimensions.
    #[must_use]
    pub const fn gripper(&self) -> &GripperGeometry {
        &self.gripper
    }

    /// Forward kinematics: every point and direction of the posture `phi`.
    #[must_use]
    pub fn forward(&self, phi: &Joints) -> Pose {
        let (r, n2) = radial_frame(phi[0]);
        let z = Vector3::z();
        let elevation = |angle: f64| {
            let (s, c) = angle.sin_cos();
            c * r + s * z
        };
        let upper = elevation(phi[1]);
        let alpha = phi[1] + phi[2];
        let n1 = elevation(alpha);
        let n3 = n1.cross(&n2);
        let (s1, c1) = phi[3].sin_cos();
        let (s2, c2) = phi[4].sin_cos();
        let axis = c1 * n1 + s1 * n3;
        let normal = -s1 * c2 * n1 - s2 * n2 + c1 * c2 * n3;
        let binormal = normal.cross(&axis);
        let shoulder = self.links.shoulder;
        let elbow = shoulder + self.links.upper_arm * upper;
        let wrist = elbow + self.links.forearm * n1;
        let centre = wrist + self.gripper.centre_offset * axis;
        let h = self.gripper.light_offset;
        Pose {
            shoulder,
            elbow,
            wrist,
            centre,
            n1,
            n2,
            n3,
            axis,
            normal,
            binormal,
            lights: [centre + h * normal, centre - h * normal],
        }
    }

    /// Inverse kinematics: the posture on the documented branch (see [`Arm`]) that puts the
    /// gripper centre `P` at `target` with normal along `normal` (any length above zero).
    ///
    /// # Errors
    /// [`IkError`]: non-finite input, zero normal, target on the shoulder's vertical axis,
    /// wrist out of reach, or normal parallel to the joint axis.
    pub fn inverse(&self, target: &Point3<f64>, normal: &Vector3<f64>) -> Result<Joints, IkError> {
        self.inverse_slid(target, normal, 0.0)
    }

    /// Inverse kinematics for the point slid out by `slide` along the gripper axis (see
    /// [`Pose::slid_out`]): the posture on the documented branch that puts that point at
    /// `target` with normal along `normal`.
    ///
    /// # Errors
    /// As [`Arm::inverse`].
    pub fn inverse_slid(
        &self,
        target: &Point3<f64>,
        normal: &Vector3<f64>,
        slide: f64,
    ) -> Result<Joints, IkError> {
        if !(target.coords.iter().chain(normal.iter()).all(|v| v.is_finite()) && slide.is_finite()) {
            return Err(IkError::NotFinite);
        }
        let norm = normal.norm();
        if norm < 1e-300 || !norm.is_finite() {
            return Err(IkError::ZeroNormal { norm });
        }
        let n = normal / norm;
        let theta1 = base_angle(&self.links, target)?;
        let (r, n2) = radial_frame(theta1);
        let across = n2.cross(&n);
        let sin_angle = across.norm();
        if sin_angle < SINGULAR_TOLERANCE {
            return Err(IkError::Singular { sin_angle });
        }
        let mut a = across / sin_angle;
        if a.dot(&(r - 2.0 * Vector3::z())) < 0.0 {
            a = -a;
        }
        let wrist = target - (self.gripper.centre_offset + slide) * a;
        let (theta2, theta3) = two_link(&self.links, &r, &wrist)?;
        let alpha = theta2 + theta3;
        let (sa, ca) = alpha.sin_cos();
        let n1 = ca * r + sa * Vector3::z();
        let n3 = n1.cross(&n2);
        let beta1 = a.dot(&n3).atan2(a.dot(&n1));
        // The direction in the plane of the arm perpendicular to a: n = cos(beta2) c - sin(beta2) n2.
        let (s1, c1) = beta1.sin_cos();
        let c = -s1 * n1 + c1 * n3;
        let beta2 = (-n.dot(&n2)).atan2(n.dot(&c));
        Ok(Joints::new(theta1, theta2, theta3, wrap_angle(beta1), wrap_angle(beta2)))
    }

    /// Whether `phi` lies on the branch that [`Arm::inverse`] returns: all angles in
    /// `(-pi, pi]`, `theta3` in `[-pi, 0]`, the gripper centre in front of the shoulder's vertical
    /// axis along `r`, and `a.(r - 2 z) >= 0`.
    #[must_use]
    pub fn is_canonical(&self, phi: &Joints) -> bool {
        self.is_canonical_slid(phi, 0.0)
    }

    /// As [`Arm::is_canonical`] for the branch of [`Arm::inverse_slid`] with the given slide.
    #[must_use]
    pub fn is_canonical_slid(&self, phi: &Joints, slide: f64) -> bool {
        use std::f64::consts::PI;
        if !phi.iter().all(|&v| v > -PI && v <= PI) || phi[2] > 0.0 {
            return false;
        }
        let pose = self.forward(phi);
        let (r, _) = radial_frame(phi[0]);
        let point = pose.slid_out(slide);
        (point - self.links.shoulder).dot(&r) > 0.0 && pose.axis.dot(&(r - 2.0 * Vector3::z())) >= 0.0
    }

    /// The analytic Jacobian of `(P, n)` (rows: the three components of `P`, then of `n`) with
    /// respect to the five joint angles.
    #[must_use]
    pub fn jacobian(&self, phi: &Joints) -> SMatrix<f64, 6, 5> {
        self.jacobian_slid(phi, 0.0)
    }

    /// The analytic Jacobian of `(P', n)`, `P'` the point slid out by `slide` along the gripper
    /// axis, with respect to the joint angles.
    #[must_use]
    pub fn jacobian_slid(&self, phi: &Joints, slide: f64) -> SMatrix<f64, 6, 5> {
        let (r, t) = radial_frame(phi[0]);
        let z = Vector3::z();
        let (s2, c2) = phi[1].sin_cos();
        let alpha = phi[1] + phi[2];
        let (sa, ca) = alpha.sin_cos();
        let gamma = alpha + phi[3];
        let (sg, cg) = gamma.sin_cos();
        let (sb, cb) = phi[4].sin_cos();
        let (l1, l2) = (self.links.upper_arm, self.links.forearm);
        let g = self.gripper.centre_offset + slide;
        // Unit vectors in the arm's vertical plane: a along the gripper axis (elevation gamma),
        // c perpendicular to it, and their counterparts for the upper arm and the forearm.
        let a = cg * r + sg * z;
        let c = -sg * r + cg * z;
        let n3 = -sa * r + ca * z;
        let up_perp = -s2 * r + c2 * z;
        let radius = l1 * c2 + l2 * ca + g * cg;
        let mut jac = SMatrix::<f64, 6, 5>::zeros();
        let columns_p =
            [radius * t, l1 * up_perp + l2 * n3 + g * c, l2 * n3 + g * c, g * c, Vector3::zeros()];
        // n = cos(beta2) c - sin(beta2) t.
        let dn_dgamma = -cb * a;
        let columns_n = [-cb * sg * t + sb * r, dn_dgamma, dn_dgamma, dn_dgamma, -sb * c - cb * t];
        for (j, (dp, dn)) in columns_p.iter().zip(columns_n.iter()).enumerate() {
            jac.fixed_view_mut::<3, 1>(0, j).copy_from(dp);
            jac.fixed_view_mut::<3, 1>(3, j).copy_from(dn);
        }
        jac
    }

    /// The arm and gripper as a URDF document (see the crate docs for the frames).
    #[must_use]
    pub fn to_urdf(&self, name: &str) -> String {
        crate::urdf::arm_urdf(name, &self.links, Some(&self.gripper))
    }
}
