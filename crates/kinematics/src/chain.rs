//! `SerialChain`: a serial chain of revolute, continuous and prismatic joints read from a URDF
//! (fixed joints folded into the transforms), its forward kinematics and the analytic Jacobian
//! of a tool point and a tool axis.
//!
//! Frames follow URDF exactly: a joint's `origin` places its frame in its parent link's frame,
//! `xyz` then fixed-axis roll-pitch-yaw (`R = Rz(yaw) Ry(pitch) Rx(roll)`); the joint turns about
//! (or slides along) its unit `axis` in that frame; the child link's frame is the joint's frame
//! after the motion. Everything returned is in the base link's frame.

pub(crate) mod error;
mod parse;
mod read;

use std::path::Path;

use nalgebra::{DMatrix, Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::ChainError;

pub use read::{MAX_URDF_BYTES, MAX_XML_DEPTH};

/// The largest number of movable joints of a [`SerialChain`] and of links of a
/// [`PlanarChain`](crate::PlanarChain).
pub const MAX_DOF: usize = 100;

/// How a movable joint of a [`SerialChain`] moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Turns about its axis within its limits.
    Revolute,
    /// Turns about its axis without limits.
    Continuous,
    /// Slides along its axis within its limits.
    Prismatic,
}

/// One movable joint: its frame relative to the previous joint's moved frame, and its axis.
#[derive(Clone, Debug, PartialEq)]
struct ChainJoint {
    /// The fixed transform from the previous movable joint's moved frame (or the base) to this
    /// joint's frame, with every fixed joint in between folded in.
    origin: Isometry3<f64>,
    /// The unit axis in the joint's frame.
    axis: Unit<Vector3<f64>>,
    /// How it moves.
    kind: JointKind,
}

impl ChainJoint {
    /// The joint's motion by `q` (radians or metres).
    fn motion(&self, q: f64) -> Isometry3<f64> {
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&self.axis, q),
            ),
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(self.axis.into_inner() * q),
                UnitQuaternion::identity(),
            ),
        }
    }
}

/// A serial chain from a base link to a tool link, with 1 to [`MAX_DOF`] movable joints,
/// validated when read: every number finite and at most 1e3 in magnitude, axes normalised,
/// limits ordered.
#[derive(Clone, Debug, PartialEq)]
pub struct SerialChain {
    /// The movable joints, base outwards; 1 to `MAX_DOF` of them.
    joints: Vec<ChainJoint>,
    /// Their names, as in the URDF.
    names: Vec<String>,
    /// Their limits `(lower, upper)`, `lower < upper`; `(-inf, inf)` for continuous joints.
    limits: Vec<(f64, f64)>,
    /// The fixed transform from the last joint's moved frame to the tool link's frame.
    tool: Isometry3<f64>,
    /// The base link's name.
    base_link: String,
    /// The tool link's name.
    tool_link: String,
}

impl SerialChain {
    /// Reads the chain from `base_link` (default: the root link of the tree) to `tool_link` out of
    /// a URDF document. Mimic tags are ignored (every movable joint is a degree of freedom).
    ///
    /// # Errors
    /// A [`ChainError`] naming the element and the value at fault: XML or URDF errors, a text over
    /// [`MAX_URDF_BYTES`] or nested deeper than [`MAX_XML_DEPTH`], duplicate names, missing
    /// links, a link with two parents, cycles, no unique root, an unreachable tool link, a
    /// non-finite or absurd number (`|x| > 1e3`) in any joint, a zero axis, `lower >= upper` on a
    /// revolute or prismatic joint (a missing `<limit>` reads as `0 0`), a floating, planar or
    /// spherical joint on the chain, or 0 or more than [`MAX_DOF`] movable joints on it.
    pub fn from_urdf_str(text: &str, base_link: Option<&str>, tool_link: &str) -> Result<Self, ChainError> {
        let robot = read::parse_robot(text)?;
        parse::build(&robot, base_link, tool_link)
    }

    /// As [`from_urdf_str`](Self::from_urdf_str), reading a regular file of at most
    /// [`MAX_URDF_BYTES`]; every error is a [`ChainError::File`] naming the file.
    ///
    /// # Errors
    /// As [`from_urdf_str`](Self::from_urdf_str), and [`ChainError::Io`] if the file cannot be
    /// read, is not a regular file or is not UTF-8.
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        base_link: Option<&str>,
        tool_link: &str,
    ) -> Result<Self, ChainError> {
        let path = path.as_ref();
        read::read_text(path)
            .and_then(|text| Self::from_urdf_str(&text, base_link, tool_link))
            .map_err(|e| ChainError::File { path: path.display().to_string(), source: Box::new(e) })
    }

    /// The number of movable joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joint limits `(lower, upper)` in radians or metres, one per movable joint;
    /// `(f64::NEG_INFINITY, f64::INFINITY)` for a continuous joint.
    #[must_use]
    pub fn limits(&self) -> &[(f64, f64)] {
        &self.limits
    }

    /// The movable joints' names, base outwards.
    #[must_use]
    pub fn joint_names(&self) -> &[String] {
        &self.names
    }

    /// How each movable joint moves, base outwards.
    pub fn joint_kinds(&self) -> impl ExactSizeIterator<Item = JointKind> + '_ {
        self.joints.iter().map(|j| j.kind)
    }

    /// The base link's name.
    #[must_use]
    pub fn base_link(&self) -> &str {
        &self.base_link
    }

    /// The tool link's name.
    #[must_use]
    pub fn tool_link(&self) -> &str {
        &self.tool_link
    }

    /// Clamps every joint value into its limits.
    ///
    /// # Panics
    /// If `q.len() != self.dof()`.
    #[track_caller]
    pub fn clamp(&self, q: &mut [f64]) {
        self.check_len(q);
        for (qi, &(lo, hi)) in q.iter_mut().zip(&self.limits) {
            *qi = qi.clamp(lo, hi);
        }
    }

    #[track_caller]
    fn check_len(&self, q: &[f64]) {
        assert_eq!(q.len(), self.joints.len(), "one joint value per movable joint");
    }

    /// The tool link's frame in the base frame for joint values `q`. Does not allocate.
    ///
    /// # Panics
    /// If `q.len() != self.dof()`.
    #[must_use]
    #[track_caller]
    pub fn forward(&self, q: &[f64]) -> Isometry3<f64> {
        self.check_len(q);
        let mut t = Isometry3::identity();
        for (j, &qi) in self.joints.iter().zip(q) {
            t = t * j.origin * j.motion(qi);
        }
        t * self.tool
    }

    /// The origins of the movable joints' frames, base outwards, then the tool link's origin
    /// (`dof + 1` points, in the base frame), for drawing the chain. Does not allocate.
    ///
    /// # Panics
    /// If `q.len() != self.dof()` or `out.len() != self.dof() + 1`.
    #[track_caller]
    pub fn joint_points_into(&self, q: &[f64], out: &mut [Point3<f64>]) {
        self.check_len(q);
        assert_eq!(out.len(), self.joints.len() + 1, "one point per joint and the tool");
        let mut t = Isometry3::identity();
        for ((j, &qi), p) in self.joints.iter().zip(q).zip(out.iter_mut()) {
            t *= j.origin;
            *p = t * Point3::origin();
            t *= j.motion(qi);
        }
        out[self.joints.len()] = t * self.tool * Point3::origin();
    }

    /// A point fixed in the tool frame (`tool_offset`, tool coordinates) and a direction fixed in
    /// it (`tool_axis`, normalised), both in the base frame. Does not allocate.
    ///
    /// # Panics
    /// If `q.len() != self.dof()`, or `tool_axis` is not finite or has (near) zero length.
    #[must_use]
    #[track_caller]
    pub fn tool_point_and_axis(
        &self,
        q: &[f64],
        tool_offset: Vector3<f64>,
        tool_axis: Vector3<f64>,
    ) -> (Point3<f64>, Unit<Vector3<f64>>) {
        let axis = unit_axis(tool_axis);
        let t = self.forward(q);
        (t * Point3::from(tool_offset), t.rotation * axis)
    }

    /// Writes the Jacobian of the tool point and tool axis (as in
    /// [`tool_point_and_axis`](Self::tool_point_and_axis)) with respect to `q` into `out`:
    /// 6 x dof, column-major, rows 0-2 `d point / d q_i`, rows 3-5 `d axis / d q_i`. For a
    /// revolute joint with world axis `w` at origin `o`, `dp = w x (p - o)` and `dn = w x n`; for a
    /// prismatic one `dp = w`, `dn = 0`. Returns the point and axis. Does not allocate.
    ///
    /// # Panics
    /// If `q.len() != self.dof()`, `out.len() != 6 * self.dof()`, or `tool_axis` is not finite or
    /// has (near) zero length.
    #[track_caller]
    pub fn jacobian_into(
        &self,
        q: &[f64],
        tool_offset: Vector3<f64>,
        tool_axis: Vector3<f64>,
        out: &mut [f64],
    ) -> (Point3<f64>, Unit<Vector3<f64>>) {
        let (p, n) = self.tool_point_and_axis(q, tool_offset, tool_axis);
        assert_eq!(out.len(), 6 * self.joints.len(), "6 x dof entries");
        let mut t = Isometry3::identity();
        for ((j, &qi), col) in self.joints.iter().zip(q).zip(out.chunks_exact_mut(6)) {
            t *= j.origin;
            let w = t.rotation * j.axis.into_inner();
            let (dp, dn) = match j.kind {
                JointKind::Revolute | JointKind::Continuous => {
                    (w.cross(&(p - Point3::from(t.translation.vector))), w.cross(&n))
                }
                JointKind::Prismatic => (w, Vector3::zeros()),
            };
            col[..3].copy_from_slice(dp.as_slice());
            col[3..].copy_from_slice(dn.as_slice());
            t *= j.motion(qi);
        }
        (p, n)
    }

    /// The Jacobian of [`jacobian_into`](Self::jacobian_into) as a 6 x dof matrix.
    ///
    /// # Panics
    /// As [`jacobian_into`](Self::jacobian_into).
    #[must_use]
    #[track_caller]
    pub fn jacobian(&self, q: &[f64], tool_offset: Vector3<f64>, tool_axis: Vector3<f64>) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(6, self.joints.len());
        self.jacobian_into(q, tool_offset, tool_axis, m.as_mut_slice());
        m
    }
}

/// The tool axis normalised.
#[track_caller]
fn unit_axis(axis: Vector3<f64>) -> Unit<Vector3<f64>> {
    match Unit::try_new(axis, 1e-12) {
        Some(u) if u.iter().all(|c| c.is_finite()) => u,
        _ => panic!("tool axis {axis:?} must be finite and of non-zero length"),
    }
}
