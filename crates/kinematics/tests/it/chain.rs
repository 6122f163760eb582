//! The URDF serial chain: the shipped UR5 and Panda against the `k` crate and against their
//! Denavit-Hartenberg tables, a known pose, and the Jacobian against central differences.

use kinematics::{JointKind, SerialChain};
use nalgebra::{DMatrix, Isometry3, Matrix4, Point3, Vector3};
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;

use crate::unit_vector;

/// The path of a shipped robot file.
pub fn robot_file(name: &str) -> String {
    format!("{}/../../configs/robots/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn ur5() -> SerialChain {
    SerialChain::from_urdf_file(robot_file("ur5.urdf"), None, "tool0").expect("the UR5 file reads")
}

fn panda(tool: &str) -> SerialChain {
    SerialChain::from_urdf_file(robot_file("panda.urdf"), None, tool).expect("the Panda file reads")
}

/// A chain with every joint type, off-axis origins and unnormalised axes.
const MIXED: &str = r#"<robot name="mixed">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/><link name="f"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.7 1.1"/><axis xyz="1 2 3"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="fixed" type="fixed"><parent link="b"/><child link="c"/><origin xyz="0 0.4 0" rpy="1 0 0.5"/></joint>
  <joint name="slide" type="prismatic"><parent link="c"/><child link="d"/>
    <origin xyz="0.2 0 0" rpy="0 0.4 0"/><axis xyz="0 -2 1"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="spin" type="continuous"><parent link="d"/><child link="e"/>
    <origin xyz="0 0 0.25" rpy="-0.2 0.1 0.3"/><axis xyz="0 1 0"/></joint>
  <joint name="end" type="fixed"><parent link="e"/><child link="f"/><origin xyz="0.05 0.06 0.07" rpy="0.5 0.6 0.7"/></joint>
</robot>"#;

/// The 4 x 4 homogeneous matrix of a pose as plain numbers, row by row.
fn rows(t: &Isometry3<f64>) -> [f64; 16] {
    let m = t.to_homogeneous();
    std::array::from_fn(|k| m[(k / 4, k % 4)])
}

/// The tool link's pose computed by the `k` crate from the same text.
fn k_pose(text: &str, names: &[String], q: &[f64], tool: &str) -> [f64; 16] {
    let chain: k::Chain<f64> = urdf_rs::read_from_string(text).expect("parses").into();
    for (name, &v) in names.iter().zip(q) {
        chain.find(name).expect("joint exists").set_joint_position_unchecked(v);
    }
    chain.update_transforms();
    let m = chain.find_link(tool).expect("link exists").world_transform().expect("updated").to_homogeneous();
    std::array::from_fn(|k| m[(k / 4, k % 4)])
}

fn max_diff(a: &[f64; 16], b: &[f64; 16]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Standard DH: `Rz(theta) Tz(d) Tx(a) Rx(alpha)`.
fn dh_standard(a: f64, d: f64, alpha: f64, theta: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    #[rustfmt::skip]
    let m = Matrix4::new(
        ct, -st * ca, st * sa, a * ct,
        st, ct * ca, -ct * sa, a * st,
        0.0, sa, ca, d,
        0.0, 0.0, 0.0, 1.0,
    );
    m
}

/// Craig's modified DH: `Rx(alpha) Tx(a) Rz(theta) Tz(d)`.
fn dh_modified(a: f64, d: f64, alpha: f64, theta: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    #[rustfmt::skip]
    let m = Matrix4::new(
        ct, -st, 0.0, a,
        st * ca, ct * ca, -sa, -d * sa,
        st * sa, ct * sa, ca, d * ca,
        0.0, 0.0, 0.0, 1.0,
    );
    m
}

fn ur5_dh(q: &[f64]) -> [f64; 16] {
    let a = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0];
    let d = [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823];
    let alpha = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
    let m = (0..6).fold(Matrix4::<f64>::identity(), |m, i| m * dh_standard(a[i], d[i], alpha[i], q[i]));
    std::array::from_fn(|k| m[(k / 4, k % 4)])
}

fn panda_dh(q: &[f64]) -> [f64; 16] {
    let a = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088];
    let d = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0];
    let alpha = [0.0, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2];
    let m = (0..7).fold(Matrix4::<f64>::identity(), |m, i| m * dh_modified(a[i], d[i], alpha[i], q[i]));
    let m: Matrix4<f64> = m * dh_modified(0.0, 0.107, 0.0, 0.0);
    std::array::from_fn(|k| m[(k / 4, k % 4)])
}

/// A posture within the chain's limits (continuous joints in `[-pi, pi]`).
fn posture(chain: &SerialChain, u: &[f64]) -> Vec<f64> {
    chain
        .limits()
        .iter()
        .zip(u)
        .map(|(&(lo, hi), &u)| {
            let (lo, hi) = (lo.max(-std::f64::consts::PI), hi.min(std::f64::consts::PI));
            lo + u * (hi - lo)
        })
        .collect()
}

fn unit_samples() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(0.0..=1.0f64, 7)
}

#[test]
fn shipped_robots_read_as_expected() {
    let ur5 = ur5();
    assert_eq!(ur5.dof(), 6);
    assert_eq!(ur5.base_link(), "base_link");
    assert_eq!(ur5.joint_names()[0], "shoulder_pan_joint");
    assert!(ur5.limits().iter().all(|&l| l == (-std::f64::consts::TAU, std::f64::consts::TAU)));
    let panda = panda("panda_link8");
    assert_eq!(panda.dof(), 7);
    assert_eq!(panda.limits()[3], (-3.0718, -0.0698));
    assert!(panda.joint_kinds().all(|k| k == JointKind::Revolute));
    let mixed = SerialChain::from_urdf_str(MIXED, None, "f").unwrap();
    assert_eq!(mixed.joint_names(), ["j1", "slide", "spin"]);
    assert_eq!(mixed.limits()[2], (f64::NEG_INFINITY, f64::INFINITY));
    let mut q = [5.0, -5.0, 1e9];
    mixed.clamp(&mut q);
    assert_eq!(q, [3.0, -0.5, 1e9]);
}

#[test]
fn known_poses() {
    let t = ur5().forward(&[0.0; 6]).translation.vector;
    let expected = Vector3::new(-(0.425 + 0.39225), -(0.10915 + 0.0823), 0.089159 - 0.09465);
    assert!((t - expected).norm() < 1e-12, "UR5 at zero: {t}");
    let t = panda("panda_link8").forward(&[0.0; 7]);
    assert!((t.translation.vector - Vector3::new(0.088, 0.0, 0.926)).norm() < 1e-12, "Panda at zero: {t}");
    // The flange points down at zero.
    assert!((t.rotation * Vector3::z() + Vector3::z()).norm() < 1e-12);
    let tcp = panda("panda_hand_tcp").forward(&[0.0; 7]).translation.vector;
    assert!((tcp - Vector3::new(0.088, 0.0, 0.926 - 0.1034)).norm() < 1e-12, "Panda TCP at zero: {tcp}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn ur5_agrees_with_k_and_dh(u in unit_samples()) {
        let chain = ur5();
        let q = posture(&chain, &u);
        let ours = rows(&chain.forward(&q));
        let text = std::fs::read_to_string(robot_file("ur5.urdf")).unwrap();
        let theirs = k_pose(&text, chain.joint_names(), &q, "tool0");
        prop_assert!(max_diff(&ours, &theirs) < 1e-9, "{ours:?} vs k {theirs:?}");
        prop_assert!(max_diff(&ours, &ur5_dh(&q)) < 1e-9, "{ours:?} vs DH {:?}", ur5_dh(&q));
    }

    #[test]
    fn panda_agrees_with_k_and_dh(u in unit_samples()) {
        let chain = panda("panda_link8");
        let q = posture(&chain, &u);
        let ours = rows(&chain.forward(&q));
        let text = std::fs::read_to_string(robot_file("panda.urdf")).unwrap();
        prop_assert!(max_diff(&ours, &k_pose(&text, chain.joint_names(), &q, "panda_link8")) < 1e-9);
        prop_assert!(max_diff(&ours, &panda_dh(&q)) < 1e-9, "{ours:?} vs DH {:?}", panda_dh(&q));
        let tcp = panda("panda_hand_tcp");
        let theirs = k_pose(&text, tcp.joint_names(), &q, "panda_hand_tcp");
        prop_assert!(max_diff(&rows(&tcp.forward(&q)), &theirs) < 1e-9);
    }

    #[test]
    fn mixed_joint_types_agree_with_k(u in unit_samples()) {
        let chain = SerialChain::from_urdf_str(MIXED, None, "f").unwrap();
        let q = posture(&chain, &u);
        let theirs = k_pose(MIXED, chain.joint_names(), &q, "f");
        prop_assert!(max_diff(&rows(&chain.forward(&q)), &theirs) < 1e-9);
    }

    #[test]
    fn jacobians_match_central_differences(
        u in unit_samples(),
        which in 0..3usize,
        offset in prop::array::uniform3(-0.3..0.3f64),
        axis in unit_vector(),
    ) {
        let chain = match which {
            0 => ur5(),
            1 => panda("panda_hand_tcp"),
            _ => SerialChain::from_urdf_str(MIXED, None, "f").unwrap(),
        };
        let q = posture(&chain, &u);
        let offset = Vector3::from(offset);
        let mut jac = vec![0.0; 6 * chain.dof()];
        let (p, n) = chain.jacobian_into(&q, offset, axis, &mut jac);
        let (p0, n0) = chain.tool_point_and_axis(&q, offset, axis);
        prop_assert!((p - p0).norm() < 1e-15 && (n.into_inner() - n0.into_inner()).norm() < 1e-15);
        prop_assert!((n.norm() - 1.0).abs() < 1e-12);
        let h = 1e-6;
        let mut numeric = DMatrix::zeros(6, chain.dof());
        for i in 0..chain.dof() {
            let (mut plus, mut minus) = (q.clone(), q.clone());
            plus[i] += h;
            minus[i] -= h;
            let (pp, np) = chain.tool_point_and_axis(&plus, offset, axis);
            let (pm, nm) = chain.tool_point_and_axis(&minus, offset, axis);
            let dp = (pp - pm) / (2.0 * h);
            let dn = (np.into_inner() - nm.into_inner()) / (2.0 * h);
            numeric.fixed_view_mut::<3, 1>(0, i).copy_from(&dp);
            numeric.fixed_view_mut::<3, 1>(3, i).copy_from(&dn);
        }
        let analytic = DMatrix::from_column_slice(6, chain.dof(), &jac);
        prop_assert!((&analytic - &numeric).amax() < 1e-7, "{analytic} vs {numeric}");
        prop_assert_eq!(chain.jacobian(&q, offset, axis), analytic);
    }
}

#[test]
#[should_panic(expected = "tool axis")]
fn zero_tool_axis_is_misuse() {
    let _ = ur5().tool_point_and_axis(&[0.0; 6], Vector3::zeros(), Vector3::zeros());
}

#[test]
fn the_last_joint_point_is_the_tool_links_origin_and_the_first_the_first_joints() {
    let chain = panda("panda_link8");
    let q = [0.3, -0.5, 0.2, -2.0, 0.1, 1.6, 0.7];
    let mut points = [Point3::origin(); 8];
    chain.joint_points_into(&q, &mut points);
    let tool = chain.forward(&q).translation.vector;
    assert!((points[7].coords - tool).norm() < 1e-12, "{:?} vs {tool:?}", points[7]);
    // Panda's first joint sits 0.333 above the base, whatever the posture.
    assert!((points[0].coords - nalgebra::Vector3::new(0.0, 0.0, 0.333)).norm() < 1e-12, "{:?}", points[0]);
}
