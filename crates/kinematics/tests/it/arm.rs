//! The 5-DOF arm with gripper.

use approx::assert_relative_eq;
use kinematics::{Arm, GripperGeometry, IkError, Joints, LinkGeometry, wrap_angle};
use nalgebra::{Point3, SMatrix, Vector3};
use proptest::prelude::*;

use crate::{unit_vector, workspace_point};

fn joints() -> impl Strategy<Value = Joints> {
    use std::f64::consts::PI;
    (-PI..PI, -PI..PI, -PI..0.0, -PI..PI, -PI..PI).prop_map(|(a, b, c, d, e)| Joints::new(a, b, c, d, e))
}

/// Sine of the angle between `n` and the joint axis direction `n2` of the arm facing `p`.
fn sin_to_joint_axis(arm: &Arm, p: &Point3<f64>, n: &Vector3<f64>) -> f64 {
    let d = p - arm.links().shoulder;
    let n2 = Vector3::new(-d.y, d.x, 0.0).normalize();
    n2.cross(n).norm()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, max_global_rejects: 100_000, ..ProptestConfig::default() })]

    #[test]
    fn forward_of_inverse_is_identity(p in workspace_point(), n in unit_vector()) {
        let arm = Arm::default();
        match arm.inverse(&p, &n) {
            Ok(phi) => {
                let pose = arm.forward(&phi);
                prop_assert!((pose.centre - p).norm() < 1e-9, "P off by {}", (pose.centre - p).norm());
                prop_assert!((pose.normal - n).norm() < 1e-9, "n off by {}", (pose.normal - n).norm());
                prop_assert!(arm.is_canonical(&phi));
            }
            Err(IkError::Singular { sin_angle }) => {
                prop_assert!(sin_angle < 1e-9);
                prop_assert!(sin_to_joint_axis(&arm, &p, &n) < 1e-8);
            }
            Err(e) => prop_assert!(false, "the workspace is reachable, got {e}"),
        }
    }

    #[test]
    fn forward_of_inverse_slid_puts_the_slid_point_on_target(
        p in workspace_point(), n in unit_vector(), slide in 0.0..0.2f64,
    ) {
        let arm = Arm::default();
        prop_assume!(sin_to_joint_axis(&arm, &p, &n) > 1e-6);
        let phi = arm.inverse_slid(&p, &n, slide).expect("reachable");
        let pose = arm.forward(&phi);
        prop_assert!((pose.slid_out(slide) - p).norm() < 1e-9);
        prop_assert!((pose.normal - n).norm() < 1e-9);
        prop_assert!(arm.is_canonical_slid(&phi, slide));
    }

    #[test]
    fn inverse_of_forward_returns_canonical_joints(phi in joints()) {
        let arm = Arm::default();
        prop_assume!(arm.is_canonical(&phi));
        let pose = arm.forward(&phi);
        // Postures with the gripper axis near the singular direction are ill-conditioned.
        prop_assume!(pose.n2.cross(&pose.normal).norm() > 1e-3);
        prop_assume!((pose.centre - arm.links().shoulder).xy().norm() > 1e-3);
        let back = arm.inverse(&pose.centre, &pose.normal).expect("FK output is reachable");
        for i in 0..5 {
            prop_assert!(wrap_angle(back[i] - phi[i]).abs() < 1e-7, "joint {i}: {} vs {}", back[i], phi[i]);
        }
    }

    #[test]
    fn normal_is_unit_and_perpendicular_to_axis(phi in joints()) {
        let pose = Arm::default().forward(&phi);
        prop_assert!((pose.normal.norm() - 1.0).abs() < 1e-12);
        prop_assert!((pose.axis.norm() - 1.0).abs() < 1e-12);
        prop_assert!(pose.normal.dot(&pose.axis).abs() < 1e-12);
        prop_assert!((pose.binormal - pose.normal.cross(&pose.axis)).norm() < 1e-12);
        prop_assert!(pose.n1.dot(&pose.n2).abs() < 1e-12 && pose.n2.z == 0.0);
    }

    #[test]
    fn equation_12_1_becomes_the_polar_form_12_2(b1 in -3.2..3.2f64, b2 in -3.2..3.2f64, theta in joints()) {
        // (12.1) with beta1 = -b1, beta2 = b2 - 90 deg gives (12.2) with polar angles (b1, b2).
        let arm = Arm::default();
        let phi = Joints::new(theta[0], theta[1], theta[2], -b1, b2 - std::f64::consts::FRAC_PI_2);
        let pose = arm.forward(&phi);
        let components = Vector3::new(pose.normal.dot(&pose.n1), pose.normal.dot(&pose.n2), pose.normal.dot(&pose.n3));
        let polar = Vector3::new(b1.sin() * b2.sin(), b2.cos(), b1.cos() * b2.sin());
        prop_assert!((components - polar).norm() < 1e-12);
    }

    #[test]
    fn jacobian_matches_central_differences(phi in joints(), slide in 0.0..0.2f64) {
        let arm = Arm::default();
        let jac = arm.jacobian_slid(&phi, slide);
        let f = |q: &Joints| {
            let pose = arm.forward(q);
            let p = pose.slid_out(slide);
            nalgebra::Vector6::new(p.x, p.y, p.z, pose.normal.x, pose.normal.y, pose.normal.z)
        };
        let h = 1e-6;
        let mut numeric = SMatrix::<f64, 6, 5>::zeros();
        for j in 0..5 {
            let mut plus = phi;
            let mut minus = phi;
            plus[j] += h;
            minus[j] -= h;
            numeric.set_column(j, &((f(&plus) - f(&minus)) / (2.0 * h)));
        }
        prop_assert!((jac - numeric).abs().max() < 1e-8, "max deviation {}", (jac - numeric).abs().max());
    }

    #[test]
    fn targets_out_of_reach_are_errors(n in unit_vector(), dir in unit_vector(), dist in 1.2..100.0f64) {
        let arm = Arm::default();
        let p = arm.links().shoulder + dist * dir;
        match arm.inverse(&p, &n) {
            Err(IkError::Unreachable { distance, max, .. }) => prop_assert!(distance > max),
            Err(IkError::Singular { .. } | IkError::OnVerticalAxis { .. }) => {}
            other => prop_assert!(false, "expected an error, got {other:?}"),
        }
    }

    #[test]
    fn gripper_capsules_have_the_brief_dimensions(phi in joints()) {
        let arm = Arm::default();
        let pose = arm.forward(&phi);
        let caps = arm.gripper_capsules(&pose);
        for jaw in caps.jaws {
            prop_assert!((jaw.length() - 0.06).abs() < 1e-12);
        }
        prop_assert!((caps.palm.length() - 0.07).abs() < 1e-12);
        prop_assert!((caps.stub.length() - 0.02).abs() < 1e-12);
        // The jaws straddle the gripper centre.
        let mid = nalgebra::center(&caps.jaws[0].at(0.5), &caps.jaws[1].at(0.5));
        prop_assert!((mid - pose.centre).norm() < 1e-12);
    }
}

#[test]
fn default_posture_is_the_documented_one() {
    let arm = Arm::default();
    let pose = arm.forward(&Joints::zeros());
    assert_relative_eq!(pose.shoulder, Point3::new(0.0, 0.0, 0.3));
    assert_relative_eq!(pose.elbow, Point3::new(0.5, 0.0, 0.3));
    assert_relative_eq!(pose.wrist, Point3::new(1.0, 0.0, 0.3));
    assert_relative_eq!(pose.centre, Point3::new(1.05, 0.0, 0.3));
    assert_relative_eq!(pose.axis, Vector3::x());
    // n3 = n1 x n2 = x x y = z, and at beta = 0 the normal is n3.
    assert_relative_eq!(pose.normal, Vector3::z());
    assert_relative_eq!(pose.lights[0], Point3::new(1.05, 0.0, 0.325));
    assert_relative_eq!(pose.slid_out(0.15), Point3::new(1.2, 0.0, 0.3));
}

#[test]
fn bad_input_gives_errors_not_panics() {
    let arm = Arm::default();
    let p = Point3::new(0.5, 0.0, 0.1);
    assert_eq!(arm.inverse(&p, &Vector3::new(f64::NAN, 0.0, 1.0)), Err(IkError::NotFinite));
    assert_eq!(arm.inverse(&Point3::new(0.5, f64::INFINITY, 0.0), &Vector3::z()), Err(IkError::NotFinite));
    assert!(matches!(arm.inverse(&p, &Vector3::zeros()), Err(IkError::ZeroNormal { .. })));
    assert!(matches!(
        arm.inverse(&Point3::new(0.0, 0.0, 0.5), &Vector3::z()),
        Err(IkError::OnVerticalAxis { .. })
    ));
    // Normal along n2 = y for a target on the x axis.
    assert!(matches!(arm.inverse(&p, &Vector3::y()), Err(IkError::Singular { .. })));
}

#[test]
fn geometry_is_validated() {
    let bad = LinkGeometry { upper_arm: -0.1, ..LinkGeometry::default() };
    let err = Arm::new(bad, GripperGeometry::default()).unwrap_err();
    assert_eq!(err.field, "links.upper_arm");
    let bad = GripperGeometry { jaw_end: 0.01, ..GripperGeometry::default() };
    let err = Arm::new(LinkGeometry::default(), bad).unwrap_err();
    assert_eq!(err.field, "gripper.jaw_end");
    assert!(err.to_string().contains("0.01"));
    let bad = LinkGeometry { shoulder: Point3::new(f64::NAN, 0.0, 0.0), ..LinkGeometry::default() };
    assert!(Arm::new(bad, GripperGeometry::default()).is_err());
}
