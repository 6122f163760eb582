//! The inverses over random link geometries, not only the default arm: forward of inverse puts
//! the controlled point and the normal on target, and inverse of forward returns the joints on
//! the documented branch, compared with `approx`'s relative tolerances.

use approx::relative_eq;
use kinematics::{Arm, GripperGeometry, IkError, Joints, LinkGeometry, WristArm, WristJoints, wrap_angle};
use nalgebra::{Point3, Vector3};
use proptest::prelude::*;

/// Links of 0.1 to 2 m, the shoulder anywhere near the origin, radii as the default.
fn links() -> impl Strategy<Value = LinkGeometry> {
    (-0.5..0.5f64, -0.5..0.5f64, 0.0..1.0f64, 0.1..2.0f64, 0.1..2.0f64).prop_map(|(x, y, z, l1, l2)| {
        LinkGeometry { shoulder: Point3::new(x, y, z), upper_arm: l1, forearm: l2, ..LinkGeometry::default() }
    })
}

/// A gripper whose centre lies 0 to 0.3 m from the wrist.
fn gripper() -> impl Strategy<Value = GripperGeometry> {
    (0.0..0.3f64).prop_map(|centre_offset| GripperGeometry { centre_offset, ..GripperGeometry::default() })
}

fn joints() -> impl Strategy<Value = Joints> {
    use std::f64::consts::PI;
    (-PI..PI, -PI..PI, -PI..-0.01, -PI..PI, -PI..PI).prop_map(|(a, b, c, d, e)| Joints::new(a, b, c, d, e))
}

/// Sine of the angle between `n` and the joint axes of the arm facing `p`.
fn sin_to_joint_axis(arm: &Arm, p: &Point3<f64>, n: &Vector3<f64>) -> f64 {
    let d = p - arm.links().shoulder;
    Vector3::new(-d.y, d.x, 0.0).normalize().cross(n).norm()
}

/// Whether two joint vectors are the same angles, relative to their size.
fn same_angles(a: &Joints, b: &Joints) -> bool {
    (0..5).all(|i| relative_eq!(wrap_angle(a[i] - b[i]), 0.0, epsilon = 1e-7))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, max_global_rejects: 1_000_000, ..ProptestConfig::default() })]

    #[test]
    fn forward_of_inverse_on_random_geometries(
        links in links(), gripper in gripper(), phi in joints(), slide in 0.0..0.3f64,
    ) {
        let arm = Arm::new(links, gripper).unwrap();
        let pose = arm.forward(&phi);
        let (target, normal) = (pose.slid_out(slide), pose.normal);
        prop_assume!(sin_to_joint_axis(&arm, &target, &normal) > 1e-3);
        prop_assume!((target - links.shoulder).xy().norm() > 1e-3 * (links.upper_arm + links.forearm));
        match arm.inverse_slid(&target, &normal, slide) {
            Ok(back) => {
                let again = arm.forward(&back);
                let scale = links.upper_arm + links.forearm;
                prop_assert!(
                    relative_eq!(again.slid_out(slide), target, epsilon = 1e-9 * scale, max_relative = 1e-9),
                    "{} vs {}", again.slid_out(slide), target
                );
                prop_assert!(relative_eq!(again.normal, normal, epsilon = 1e-9, max_relative = 1e-9));
                prop_assert!(arm.is_canonical_slid(&back, slide));
                if arm.is_canonical_slid(&phi, slide) {
                    prop_assert!(same_angles(&back, &phi), "{back} vs {phi}");
                }
            }
            // The posture drawn reaches the target, but on another branch: the documented
            // branch's wrist may then lie out of reach.
            Err(IkError::Unreachable { .. }) => prop_assert!(!arm.is_canonical_slid(&phi, slide)),
            Err(e) => prop_assert!(false, "{e}"),
        }
    }

    #[test]
    fn the_wrist_arm_inverts_on_random_geometries(links in links(), t1 in -3.1..3.1f64, t2 in -3.1..3.1f64, t3 in -3.1..-0.01f64) {
        let arm = WristArm::new(links).unwrap();
        let theta = WristJoints::new(t1, t2, t3);
        let wrist = arm.forward(&theta).wrist;
        prop_assume!((wrist - links.shoulder).xy().norm() > 1e-3 * (links.upper_arm + links.forearm));
        let back = arm.inverse(&wrist).expect("a point the arm reaches");
        let scale = links.upper_arm + links.forearm;
        prop_assert!(relative_eq!(arm.forward(&back).wrist, wrist, epsilon = 1e-9 * scale, max_relative = 1e-9));
        prop_assert!(arm.is_canonical(&back));
        if arm.is_canonical(&theta) {
            for i in 0..3 {
                prop_assert!(relative_eq!(wrap_angle(back[i] - theta[i]), 0.0, epsilon = 1e-7));
            }
        }
    }
}
