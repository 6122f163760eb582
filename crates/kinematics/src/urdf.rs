//! URDF export: the arm as a kinematic tree of revolute joints whose origins and axes reproduce
//! this crate's forward kinematics.
//!
//! Frames: `base` is the world frame. `theta1` turns about `+z` at the shoulder; `theta2`,
//! `theta3` and `beta1` turn about `-y` of their parent (positive angles raise the link); each
//! link points along its local `+x`. `beta2` rolls the gripper about its axis `+x`; in the
//! `gripper` link, `+x` is the axis `a`, `+y` is `b = n x a` and `+z` is the normal `n`. Fixed
//! frames `gripper_centre`, `light_plus` and `light_minus` mark `P` and the two lights; the arm
//! without gripper ends in the fixed frame `end_effector` at the wrist.

use std::fmt::Write;

use crate::{GripperGeometry, LinkGeometry};

pub(crate) fn arm_urdf(name: &str, links: &LinkGeometry, gripper: Option<&GripperGeometry>) -> String {
    let mut out = String::new();
    let pi = std::f64::consts::PI;
    let _ = writeln!(out, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(out, r#"<robot name="{}">"#, xml_escape(name));
    let _ = writeln!(out, r#"  <link name="base"/>"#);
    let s = links.shoulder;
    revolute(&mut out, "theta1", "base", "turntable", [s.x, s.y, s.z], [0.0, 0.0, 1.0], pi);
    let _ = writeln!(out, r#"  <link name="turntable"/>"#);
    revolute(&mut out, "theta2", "turntable", "upper_arm", [0.0; 3], [0.0, -1.0, 0.0], pi);
    rod_link(&mut out, "upper_arm", links.upper_arm, links.upper_arm_radius);
    revolute(&mut out, "theta3", "upper_arm", "forearm", [links.upper_arm, 0.0, 0.0], [0.0, -1.0, 0.0], pi);
    rod_link(&mut out, "forearm", links.forearm, links.forearm_radius);
    match gripper {
        None => {
            fixed(&mut out, "end_effector_joint", "forearm", "end_effector", [links.forearm, 0.0, 0.0]);
            let _ = writeln!(out, r#"  <link name="end_effector"/>"#);
        }
        Some(g) => {
            revolute(&mut out, "beta1", "forearm", "wrist", [links.forearm, 0.0, 0.0], [0.0, -1.0, 0.0], pi);
            let _ = writeln!(out, r#"  <link name="wrist"/>"#);
            revolute(&mut out, "beta2", "wrist", "gripper", [0.0; 3], [1.0, 0.0, 0.0], pi);
            gripper_link(&mut out, g);
            fixed(&mut out, "gripper_centre_joint", "gripper", "gripper_centre", [g.centre_offset, 0.0, 0.0]);
            let _ = writeln!(out, r#"  <link name="gripper_centre"/>"#);
            fixed(
                &mut out,
                "light_plus_joint",
                "gripper",
                "light_plus",
                [g.centre_offset, 0.0, g.light_offset],
            );
            let _ = writeln!(out, r#"  <link name="light_plus"/>"#);
            fixed(
                &mut out,
                "light_minus_joint",
                "gripper",
                "light_minus",
                [g.centre_offset, 0.0, -g.light_offset],
            );
            let _ = writeln!(out, r#"  <link name="light_minus"/>"#);
        }
    }
    let _ = writeln!(out, "</robot>");
    out
}

fn revolute(
    out: &mut String,
    name: &str,
    parent: &str,
    child: &str,
    xyz: [f64; 3],
    axis: [f64; 3],
    limit: f64,
) {
    let _ = writeln!(out, r#"  <joint name="{name}" type="revolute">"#);
    let _ = writeln!(out, r#"    <parent link="{parent}"/>"#);
    let _ = writeln!(out, r#"    <child link="{child}"/>"#);
    let _ = writeln!(out, r#"    <origin xyz="{} {} {}" rpy="0 0 0"/>"#, xyz[0], xyz[1], xyz[2]);
    let _ = writeln!(out, r#"    <axis xyz="{} {} {}"/>"#, axis[0], axis[1], axis[2]);
    let _ = writeln!(out, r#"    <limit lower="{}" upper="{limit}" effort="100" velocity="2"/>"#, -limit);
    let _ = writeln!(out, "  </joint>");
}

fn fixed(out: &mut String, name: &str, parent: &str, child: &str, xyz: [f64; 3]) {
    let _ = writeln!(out, r#"  <joint name="{name}" type="fixed">"#);
    let _ = writeln!(out, r#"    <parent link="{parent}"/>"#);
    let _ = writeln!(out, r#"    <child link="{child}"/>"#);
    let _ = writeln!(out, r#"    <origin xyz="{} {} {}" rpy="0 0 0"/>"#, xyz[0], xyz[1], xyz[2]);
    let _ = writeln!(out, "  </joint>");
}

/// A link drawn as a cylinder of the given length along its local `+x`.
fn rod_link(out: &mut String, name: &str, length: f64, radius: f64) {
    let half_pi = std::f64::consts::FRAC_PI_2;
    let _ = writeln!(out, r#"  <link name="{name}">"#);
    for tag in ["visual", "collision"] {
        let _ = writeln!(out, "    <{tag}>");
        let _ = writeln!(out, r#"      <origin xyz="{} 0 0" rpy="0 {half_pi} 0"/>"#, length / 2.0);
        let _ =
            writeln!(out, r#"      <geometry><cylinder radius="{radius}" length="{length}"/></geometry>"#);
        let _ = writeln!(out, "    </{tag}>");
    }
    let _ = writeln!(out, "  </link>");
}

/// The gripper link: stub, palm and two jaws as boxes of the finger thickness.
fn gripper_link(out: &mut String, g: &GripperGeometry) {
    let t = 2.0 * g.finger_radius;
    let jaw_len = g.jaw_end - g.jaw_start;
    let parts = [
        ([g.jaw_start / 2.0, 0.0, 0.0], [g.jaw_start, t, t]),
        ([g.jaw_start, 0.0, 0.0], [t, 2.0 * g.jaw_offset, t]),
        ([(g.jaw_start + g.jaw_end) / 2.0, g.jaw_offset, 0.0], [jaw_len, t, t]),
        ([(g.jaw_start + g.jaw_end) / 2.0, -g.jaw_offset, 0.0], [jaw_len, t, t]),
    ];
    let _ = writeln!(out, r#"  <link name="gripper">"#);
    for tag in ["visual", "collision"] {
        for (xyz, size) in parts {
            let _ = writeln!(out, "    <{tag}>");
            let _ = writeln!(out, r#"      <origin xyz="{} {} {}" rpy="0 0 0"/>"#, xyz[0], xyz[1], xyz[2]);
            let _ = writeln!(
                out,
                r#"      <geometry><box size="{} {} {}"/></geometry>"#,
                size[0], size[1], size[2]
            );
            let _ = writeln!(out, "    </{tag}>");
        }
    }
    let _ = writeln!(out, "  </link>");
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
