//! The collision geometry of the arm: capsules (segments with a radius), the distance between
//! two segments, the arm's and the gripper's capsules in a posture, and a bound on how far the
//! arm moves for a change of its joints.

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use crate::{Arm, Joints, Pose, Segment};

/// A part of the arm that can hit something.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ArmPart {
    /// Shoulder to elbow.
    UpperArm,
    /// Elbow to wrist.
    Forearm,
    /// Wrist to palm.
    Stub,
    /// The bar joining the jaws.
    Palm,
    /// Either jaw.
    Jaw,
}

impl ArmPart {
    /// Every part, in a fixed order.
    pub const ALL: [Self; 5] = [Self::UpperArm, Self::Forearm, Self::Stub, Self::Palm, Self::Jaw];

    /// Its name in reports.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::UpperArm => "upper_arm",
            Self::Forearm => "forearm",
            Self::Stub => "stub",
            Self::Palm => "palm",
            Self::Jaw => "jaw",
        }
    }
}

/// A segment with a radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    /// The axis.
    pub segment: Segment,
    /// The radius.
    pub radius: f64,
}

impl Capsule {
    /// Whether two capsules overlap (their axes are closer than the sum of the radii).
    #[must_use]
    pub fn overlaps(&self, other: &Self) -> bool {
        segment_distance(&self.segment, &other.segment) < self.radius + other.radius
    }
}

/// The capsule axes of the gripper for collision checks (all of radius
/// [`crate::GripperGeometry::finger_radius`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GripperCapsules {
    /// The two jaws, at `+b` and `-b`, from `jaw_start` to `jaw_end` along `a`.
    pub jaws: [Segment; 2],
    /// The palm joining the jaws at `jaw_start`.
    pub palm: Segment,
    /// The stub from the wrist to the palm.
    pub stub: Segment,
}

/// The smallest distance between two segments (closest points of two segments, after
/// Ericson, *Real-Time Collision Detection*, section 5.1.9), robust for degenerate segments.
#[must_use]
pub fn segment_distance(p: &Segment, q: &Segment) -> f64 {
    let d1 = p.end - p.start;
    let d2 = q.end - q.start;
    let r = p.start - q.start;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let f = d2.dot(&r);
    let eps = 1e-300;
    let (s, t) = if a <= eps && e <= eps {
        (0.0, 0.0)
    } else if a <= eps {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > 1e-15 * a * e { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    let cp: Point3<f64> = p.start + s * d1;
    let cq: Point3<f64> = q.start + t * d2;
    (cp - cq).norm()
}

impl Arm {
    /// The gripper's capsule axes in the posture `pose`.
    #[must_use]
    pub fn gripper_capsules(&self, pose: &Pose) -> GripperCapsules {
        let g = self.gripper();
        let along = |s: f64| pose.wrist + s * pose.axis;
        let side = g.jaw_offset * pose.binormal;
        let jaw = |sign: f64| Segment::new(along(g.jaw_start) + sign * side, along(g.jaw_end) + sign * side);
        GripperCapsules {
            jaws: [jaw(1.0), jaw(-1.0)],
            palm: Segment::new(along(g.jaw_start) + side, along(g.jaw_start) - side),
            stub: Segment::new(pose.wrist, along(g.jaw_start)),
        }
    }

    /// The capsules of the arm and gripper in posture `phi`, with the part each belongs to:
    /// upper arm, forearm, stub, palm and the two jaws.
    #[must_use]
    pub fn capsules(&self, phi: &Joints) -> [(ArmPart, Capsule); 6] {
        let pose = self.forward(phi);
        let g = self.gripper_capsules(&pose);
        let links = self.links();
        let finger = self.gripper().finger_radius;
        let cap = |segment, radius| Capsule { segment, radius };
        [
            (ArmPart::UpperArm, cap(Segment::new(pose.shoulder, pose.elbow), links.upper_arm_radius)),
            (ArmPart::Forearm, cap(Segment::new(pose.elbow, pose.wrist), links.forearm_radius)),
            (ArmPart::Stub, cap(g.stub, finger)),
            (ArmPart::Palm, cap(g.palm, finger)),
            (ArmPart::Jaw, cap(g.jaws[0], finger)),
            (ArmPart::Jaw, cap(g.jaws[1], finger)),
        ]
    }

    /// The first part of the arm in posture `phi` that overlaps `obstacle`, if any.
    #[must_use]
    pub fn collision(&self, phi: &Joints, obstacle: &Capsule) -> Option<ArmPart> {
        self.capsules(phi).iter().find(|(_, c)| c.overlaps(obstacle)).map(|(part, _)| *part)
    }

    /// An upper bound on how far any point of the arm moves when the joints change by `delta`:
    /// each joint turns every point by at most the angle times its distance from the joint's
    /// axis, which is at most the arm's full length from the shoulder.
    #[must_use]
    pub fn max_displacement(&self, delta: &Joints) -> f64 {
        let links = self.links();
        let g = self.gripper();
        let reach =
            links.upper_arm + links.forearm + g.jaw_end.max(g.centre_offset + g.light_offset) + g.jaw_offset;
        delta.iter().map(|d| d.abs()).sum::<f64>() * reach
    }
}
