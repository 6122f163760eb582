//! The 3-DOF arm without gripper (chapter 11).

use kinematics::{IkError, WristArm, WristJoints, wrap_angle};
use nalgebra::{Matrix3, Point3};
use proptest::prelude::*;

use crate::{unit_vector, workspace_point};

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, max_global_rejects: 100_000, ..ProptestConfig::default() })]

    #[test]
    fn forward_of_inverse_is_identity(p in workspace_point()) {
        let arm = WristArm::default();
        let theta = arm.inverse(&p).expect("the workspace is reachable");
        prop_assert!((arm.forward(&theta).wrist - p).norm() < 1e-9);
        prop_assert!(arm.is_canonical(&theta));
    }

    #[test]
    fn inverse_of_forward_is_identity(t1 in -3.1..3.1f64, t2 in -3.1..3.1f64, t3 in -3.1..-0.01f64) {
        let arm = WristArm::default();
        let theta = WristJoints::new(t1, t2, t3);
        prop_assume!(arm.is_canonical(&theta));
        let wrist = arm.forward(&theta).wrist;
        prop_assume!((wrist - arm.links().shoulder).xy().norm() > 1e-3);
        let back = arm.inverse(&wrist).expect("reachable");
        for i in 0..3 {
            prop_assert!(wrap_angle(back[i] - theta[i]).abs() < 1e-7);
        }
    }

    #[test]
    fn jacobian_matches_central_differences(t1 in -3.1..3.1f64, t2 in -3.1..3.1f64, t3 in -3.1..3.1f64) {
        let arm = WristArm::default();
        let theta = WristJoints::new(t1, t2, t3);
        let h = 1e-6;
        let mut numeric = Matrix3::zeros();
        for j in 0..3 {
            let mut plus = theta;
            let mut minus = theta;
            plus[j] += h;
            minus[j] -= h;
            numeric.set_column(j, &((arm.forward(&plus).wrist - arm.forward(&minus).wrist) / (2.0 * h)));
        }
        prop_assert!((arm.jacobian(&theta) - numeric).abs().max() < 1e-8);
    }

    #[test]
    fn targets_out_of_reach_are_errors(dir in unit_vector(), dist in 1.0001..50.0f64) {
        let arm = WristArm::default();
        let p = arm.links().shoulder + dist * dir;
        let result = arm.inverse(&p);
        let is_error = matches!(result, Err(IkError::Unreachable { .. } | IkError::OnVerticalAxis { .. }));
        prop_assert!(is_error, "expected an error, got {:?}", result);
    }
}

#[test]
fn non_finite_target_is_an_error() {
    let arm = WristArm::default();
    assert_eq!(arm.inverse(&Point3::new(f64::NAN, 0.0, 0.0)), Err(IkError::NotFinite));
}
