//! The gripper's signal `(v, y)` against the cylinder's `(u, x)`.

use kinematics::{Arm, GripperGeometry, LinkGeometry};
use nalgebra::{Point3, Vector3};
use proptest::prelude::*;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use stereo::StereoRig;

fn workspace_point() -> impl Strategy<Value = Point3<f64>> {
    (0.3..=0.7f64, -0.35..=0.35f64, 0.0..=0.2f64).prop_map(|(x, y, z)| Point3::new(x, y, z))
}

fn unit_vector() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..=1.0f64, 0.0..std::f64::consts::TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).sqrt();
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    /// With the gripper centre on the cylinder's centre, its normal along the axis and the
    /// lights as far apart as the cylinder is long, the lights are the cylinder's ends: the
    /// gripper's signal equals the cylinder's, orientation up to sign.
    #[test]
    fn grasped_cylinder_and_gripper_signals_agree(c in workspace_point(), axis in unit_vector()) {
        let length = 0.1;
        let gripper = GripperGeometry { light_offset: length / 2.0, ..GripperGeometry::default() };
        let arm = Arm::new(LinkGeometry::default(), gripper).expect("valid geometry");
        let phi = match arm.inverse(&c, &axis) {
            Ok(phi) => phi,
            Err(_) => return Ok(()), // singular orientation: checked in the kinematics crate
        };
        let pose = arm.forward(&phi);
        let rig = StereoRig::default();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let cyl = rig.observe_cylinder(&c, &axis, length, &mut rng).expect("visible");
        let grip = rig.observe_gripper(&pose.centre, &pose.lights, &mut rng).expect("visible");
        prop_assert!((cyl.position - grip.position).norm() < 1e-9);
        let same = (cyl.orientation - grip.orientation).norm();
        let opposite = (cyl.orientation + grip.orientation).norm();
        prop_assert!(same.min(opposite) < 1e-9, "y differs from +-x by {}", same.min(opposite));
    }
}
