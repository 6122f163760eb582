//! The collision model: the arm, the gripper and the cylinder as capsules (segments with a
//! radius), posture checks, and path checks fine enough not to step through the cylinder.

use kinematics::{Arm, Joints, Segment};
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::Cylinder;

/// A part of the arm that can hit the cylinder.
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

/// The cylinder as a capsule: its axis segment and its radius.
#[must_use]
pub fn cylinder_capsule(c: &Cylinder, length: f64, radius: f64) -> Capsule {
    let half: Vector3<f64> = 0.5 * length * c.axis;
    Capsule { segment: Segment::new(c.centre - half, c.centre + half), radius }
}

/// The capsules of the arm and gripper in posture `phi`, with the part each belongs to.
#[must_use]
pub fn arm_capsules(arm: &Arm, phi: &Joints) -> [(ArmPart, Capsule); 6] {
    let pose = arm.forward(phi);
    let g = arm.gripper_capsules(&pose);
    let links = arm.links();
    let finger = arm.gripper().finger_radius;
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
pub fn posture_collision(arm: &Arm, phi: &Joints, obstacle: &Capsule) -> Option<ArmPart> {
    arm_capsules(arm, phi).iter().find(|(_, c)| c.overlaps(obstacle)).map(|(part, _)| *part)
}

/// A collision found on a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathCollision {
    /// The part that hits.
    pub part: ArmPart,
    /// Where on the path, from 0 (start) to 1 (end).
    pub at: f64,
}

/// An upper bound on how far any point of the arm moves when the joints change by `delta`:
/// each joint turns every point by at most the angle times its distance from the joint's axis,
/// which is at most the arm's full length from the shoulder.
#[must_use]
pub fn max_displacement(arm: &Arm, delta: &Joints) -> f64 {
    let links = arm.links();
    let g = arm.gripper();
    let reach =
        links.upper_arm + links.forearm + g.jaw_end.max(g.centre_offset + g.light_offset) + g.jaw_offset;
    delta.iter().map(|d| d.abs()).sum::<f64>() * reach
}

/// Checks the straight joint-space path from `from` to `to` (excluding `from`, including `to`)
/// at postures no point of the arm moves more than `resolution` metres between; the first
/// collision with `obstacle`, if any.
///
/// # Panics
/// If `resolution` is not positive.
#[track_caller]
#[must_use]
pub fn path_collision(
    arm: &Arm,
    from: &Joints,
    to: &Joints,
    obstacle: &Capsule,
    resolution: f64,
) -> Option<PathCollision> {
    assert!(resolution > 0.0, "path resolution must be positive");
    let delta = to - from;
    let steps = ((max_displacement(arm, &delta) / resolution).ceil() as usize).max(1);
    (1..=steps).find_map(|k| {
        let at = k as f64 / steps as f64;
        posture_collision(arm, &(from + at * delta), obstacle).map(|part| PathCollision { part, at })
    })
}
