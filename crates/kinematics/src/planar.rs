//! The two-link planar solution shared by both arms (elbow-up branch).

use nalgebra::{Point3, Vector3};

use crate::{IkError, LinkGeometry, wrap_angle};

/// Horizontal unit vector `r = (cos theta1, sin theta1, 0)` and the joint-axis direction
/// `n2 = (-sin theta1, cos theta1, 0)`.
pub(crate) fn radial_frame(theta1: f64) -> (Vector3<f64>, Vector3<f64>) {
    let (s, c) = theta1.sin_cos();
    (Vector3::new(c, s, 0.0), Vector3::new(-s, c, 0.0))
}

/// Below this horizontal distance from the vertical axis `theta1` is undefined.
pub(crate) const AXIS_TOLERANCE: f64 = 1e-12;

/// `theta1 = atan2` of the target's horizontal offset from the shoulder.
pub(crate) fn base_angle(links: &LinkGeometry, target: &Point3<f64>) -> Result<f64, IkError> {
    let d = target - links.shoulder;
    let horizontal = d.x.hypot(d.y);
    if horizontal < AXIS_TOLERANCE {
        return Err(IkError::OnVerticalAxis { horizontal_distance: horizontal });
    }
    Ok(d.y.atan2(d.x))
}

/// Solves `theta2, theta3` (elbow up: `theta3` in `[-pi, 0]`) that put the wrist at `wrist`,
/// which must lie in the vertical plane of `theta1` (radial unit vector `r`).
pub(crate) fn two_link(
    links: &LinkGeometry,
    r: &Vector3<f64>,
    wrist: &Point3<f64>,
) -> Result<(f64, f64), IkError> {
    let d = wrist - links.shoulder;
    let rho = d.dot(r);
    let h = d.z;
    let dist = rho.hypot(h);
    let (l1, l2) = (links.upper_arm, links.forearm);
    let (min, max) = (links.min_reach(), links.max_reach());
    // A tiny tolerance lets exactly stretched postures (FK of theta3 = 0) solve.
    let tol = 1e-12 * max;
    if !(dist >= min - tol && dist <= max + tol) || dist < AXIS_TOLERANCE {
        return Err(IkError::Unreachable { distance: dist, min, max });
    }
    let c3 = ((dist * dist - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let theta3 = -c3.acos();
    let (s3, c3) = theta3.sin_cos();
    let theta2 = wrap_angle(h.atan2(rho) - (l2 * s3).atan2(l1 + l2 * c3));
    Ok((theta2, theta3))
}
