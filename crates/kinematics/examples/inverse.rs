//! Inverse kinematics and URDF export: the posture that grasps a cylinder, checked by forward
//! kinematics; the same for the slid-out point of the grasp strategy; what an unreachable
//! target and a singular one give; and the arm as a URDF document.
//!
//! Run with `cargo run --release -p visuomotor-kinematics --example inverse`.

use kinematics::{Arm, GripperGeometry, IkError, LinkGeometry};
use nalgebra::{Point3, Vector3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = Arm::default();
    let (centre, axis) = (Point3::new(0.55, 0.2, 0.05), Vector3::new(0.3, -0.2, 0.93).normalize());
    let phi = arm.inverse(&centre, &axis)?;
    let pose = arm.forward(&phi);
    println!("grasp of a cylinder at {:.3?}, axis {:.3?}:", centre.coords.as_slice(), axis.as_slice());
    println!("  joints (theta1, theta2, theta3, beta1, beta2) = {:.4?}", phi.as_slice());
    println!(
        "  forward kinematics: centre off by {:.2e} m, normal off by {:.2e}",
        (pose.centre - centre).norm(),
        (pose.normal - axis).norm()
    );
    println!("  wrist {:.4?}, gripper axis {:.4?}", pose.wrist.coords.as_slice(), pose.axis.as_slice());
    // The grasp strategy's pre-grasp posture: the point 0.15 in front of the gripper on the
    // cylinder instead of the gripper centre.
    let pre = arm.inverse_slid(&centre, &axis, 0.15)?;
    println!(
        "  pre-grasp posture (slid-out point on the centre): {:.4?}, gripper centre {:.3} m back",
        pre.as_slice(),
        (arm.forward(&pre).centre - centre).norm()
    );
    match arm.inverse(&Point3::new(1.5, 0.0, 0.3), &axis) {
        Err(e @ IkError::Unreachable { .. }) => println!("a target 1.5 m out: {e}"),
        other => println!("a target 1.5 m out: unexpected {other:?}"),
    }
    // An axis horizontal and across the arm's vertical plane, along the joint axes: the normal
    // cannot lie along it with the gripper in that plane.
    let across = Vector3::new(-centre.y, centre.x, 0.0);
    match arm.inverse(&centre, &across) {
        Err(e @ IkError::Singular { .. }) => println!("an axis along the joint axes: {e}"),
        other => println!("an axis along the joint axes: unexpected {other:?}"),
    }
    // Another arm: longer links, a longer gripper.
    let long = Arm::new(
        LinkGeometry { upper_arm: 0.7, forearm: 0.6, ..LinkGeometry::default() },
        GripperGeometry { centre_offset: 0.08, ..GripperGeometry::default() },
    )?;
    let far = Point3::new(0.9, -0.3, 0.2);
    let phi = long.inverse(&far, &axis)?;
    println!(
        "a longer arm reaches {:.3?}: off by {:.2e} m",
        far.coords.as_slice(),
        (long.forward(&phi).centre - far).norm()
    );
    let urdf = arm.to_urdf("visuomotor_arm");
    println!(
        "URDF: {} lines, {} joints; the first lines:",
        urdf.lines().count(),
        urdf.matches("<joint ").count()
    );
    for line in urdf.lines().take(6) {
        println!("  {line}");
    }
    Ok(())
}
