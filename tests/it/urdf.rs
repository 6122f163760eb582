//! The exported URDF, loaded by the `k` kinematics library, gives the crate's own poses.

use kinematics::{Arm, Joints, WristArm, WristJoints};
use proptest::prelude::*;

fn chain(text: &str) -> k::Chain<f64> {
    let robot = urdf_rs::read_from_string(text).expect("exported URDF parses");
    k::Chain::from(robot)
}

fn link_position(chain: &k::Chain<f64>, link: &str) -> [f64; 3] {
    let node = chain.find_link(link).unwrap_or_else(|| panic!("link {link} exists"));
    let t = node.world_transform().expect("transforms updated").translation.vector;
    [t.x, t.y, t.z]
}

fn link_axis_z(chain: &k::Chain<f64>, link: &str) -> [f64; 3] {
    let node = chain.find_link(link).expect("link exists");
    let z = node.world_transform().expect("transforms updated").rotation * k::Vector3::z();
    [z.x, z.y, z.z]
}

fn close(a: [f64; 3], b: &nalgebra::Point3<f64>) -> bool {
    (a[0] - b.x).abs() < 1e-9 && (a[1] - b.y).abs() < 1e-9 && (a[2] - b.z).abs() < 1e-9
}

fn set(chain: &k::Chain<f64>, names: &[&str], values: &[f64]) {
    for (name, &v) in names.iter().zip(values) {
        chain.find(name).expect("joint exists").set_joint_position(v).expect("within limits");
    }
    chain.update_transforms();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn arm_urdf_reproduces_forward_kinematics(
        t1 in -3.1..3.1f64, t2 in -3.1..3.1f64, t3 in -3.1..3.1f64, b1 in -3.1..3.1f64, b2 in -3.1..3.1f64,
    ) {
        let arm = Arm::default();
        let urdf = chain(&arm.to_urdf("arm"));
        let phi = Joints::new(t1, t2, t3, b1, b2);
        set(&urdf, &["theta1", "theta2", "theta3", "beta1", "beta2"], phi.as_slice());
        let pose = arm.forward(&phi);
        prop_assert!(close(link_position(&urdf, "upper_arm"), &pose.shoulder));
        prop_assert!(close(link_position(&urdf, "forearm"), &pose.elbow));
        prop_assert!(close(link_position(&urdf, "wrist"), &pose.wrist));
        prop_assert!(close(link_position(&urdf, "gripper_centre"), &pose.centre));
        prop_assert!(close(link_position(&urdf, "light_plus"), &pose.lights[0]));
        prop_assert!(close(link_position(&urdf, "light_minus"), &pose.lights[1]));
        let n = link_axis_z(&urdf, "gripper");
        prop_assert!(close(n, &nalgebra::Point3::from(pose.normal)));
    }

    #[test]
    fn wrist_arm_urdf_reproduces_forward_kinematics(t1 in -3.1..3.1f64, t2 in -3.1..3.1f64, t3 in -3.1..3.1f64) {
        let arm = WristArm::default();
        let urdf = chain(&arm.to_urdf("arm"));
        let theta = WristJoints::new(t1, t2, t3);
        set(&urdf, &["theta1", "theta2", "theta3"], theta.as_slice());
        let pose = arm.forward(&theta);
        prop_assert!(close(link_position(&urdf, "forearm"), &pose.elbow));
        prop_assert!(close(link_position(&urdf, "end_effector"), &pose.wrist));
    }
}
