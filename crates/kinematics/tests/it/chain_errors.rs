//! Hostile URDF input: each malformed document is a `ChainError` naming the element and the
//! value, never a panic or a NaN.

use kinematics::{ChainError, MAX_DOF, MAX_URDF_BYTES, SerialChain};
use proptest::prelude::*;

use crate::chain::robot_file;

/// A revolute joint `name` from `parent` to `child` with the given origin, axis and limit.
fn joint(name: &str, parent: &str, child: &str, xyz: &str, axis: &str, limit: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
        <origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/><limit {limit} effort="1" velocity="1"/></joint>"#
    )
}

const LIMIT: &str = r#"lower="-1" upper="1""#;

/// A robot of links `a`, `b`, `c` and the given joints.
fn robot(joints: &str) -> String {
    format!(r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>{joints}</robot>"#)
}

/// Two revolute joints a -> b -> c, with `(xyz, axis, limit)` of the second one.
fn two(xyz: &str, axis: &str, limit: &str) -> String {
    robot(&(joint("j1", "a", "b", "0 0 0", "0 0 1", LIMIT) + &joint("j2", "b", "c", xyz, axis, limit)))
}

fn err(text: &str, base: Option<&str>, tool: &str) -> ChainError {
    match SerialChain::from_urdf_str(text, base, tool) {
        Ok(chain) => panic!("{text} gave a chain of {} joints", chain.dof()),
        Err(e) => {
            assert!(!e.to_string().is_empty());
            e
        }
    }
}

#[test]
fn a_valid_chain_reads() {
    let chain = SerialChain::from_urdf_str(&two("0 0 1", "0 0 2", LIMIT), None, "c").unwrap();
    assert_eq!(chain.dof(), 2);
    assert_eq!(chain.base_link(), "a");
}

#[test]
fn xml_errors() {
    for text in [
        "",
        "not xml",
        "<robot name='r'><link name='a'></robot>",
        "<robot><joint name='j' type='hinge'/></robot>",
    ] {
        assert!(matches!(err(text, None, "a"), ChainError::Xml { .. }), "{text}");
    }
    let deep = format!("<robot name='r'>{}{}</robot>", "<x>".repeat(10_000), "</x>".repeat(10_000));
    let e = err(&deep, None, "a");
    assert!(e.to_string().contains("nested"), "{e}");
}

#[test]
fn missing_and_duplicate_links() {
    let text = robot(&joint("j1", "a", "nowhere", "0 0 0", "0 0 1", LIMIT));
    assert_eq!(
        err(&text, None, "b"),
        ChainError::MissingLink { referenced_by: r#"joint "j1""#.into(), link: "nowhere".into() }
    );
    let text = two("0 0 0", "0 0 1", LIMIT);
    assert_eq!(
        err(&text, None, "z"),
        ChainError::MissingLink { referenced_by: "tool link".into(), link: "z".into() }
    );
    assert_eq!(
        err(&text, Some("y"), "c"),
        ChainError::MissingLink { referenced_by: "base link".into(), link: "y".into() }
    );
    let text = text.replace(r#"<link name="c"/>"#, r#"<link name="c"/><link name="a"/>"#);
    assert_eq!(err(&text, None, "c"), ChainError::DuplicateName { element: "link", name: "a".into() });
    let text = robot(
        &(joint("j", "a", "b", "0 0 0", "0 0 1", LIMIT) + &joint("j", "b", "c", "0 0 0", "0 0 1", LIMIT)),
    );
    assert_eq!(err(&text, None, "c"), ChainError::DuplicateName { element: "joint", name: "j".into() });
}

#[test]
fn tree_errors() {
    // c hangs off a beside b: not below b.
    let text = robot(
        &(joint("j1", "a", "b", "0 0 0", "0 0 1", LIMIT) + &joint("j2", "a", "c", "0 0 0", "0 0 1", LIMIT)),
    );
    assert_eq!(err(&text, Some("b"), "c"), ChainError::Unreachable { base: "b".into(), tool: "c".into() });
    let text = robot(
        &(joint("j1", "a", "c", "0 0 0", "0 0 1", LIMIT) + &joint("j2", "b", "c", "0 0 0", "0 0 1", LIMIT)),
    );
    assert_eq!(
        err(&text, None, "c"),
        ChainError::TwoParents { link: "c".into(), first: "j1".into(), second: "j2".into() }
    );
    let text = robot(
        &(joint("j1", "b", "c", "0 0 0", "0 0 1", LIMIT) + &joint("j2", "c", "b", "0 0 0", "0 0 1", LIMIT)),
    );
    assert!(matches!(err(&text, Some("b"), "c"), ChainError::Cycle { .. }));
    let text = robot(&joint("j1", "b", "b", "0 0 0", "0 0 1", LIMIT));
    assert_eq!(err(&text, None, "b"), ChainError::Cycle { link: "b".into() });
    // Two roots (b alone) and no base named.
    let text = robot(&joint("j1", "a", "c", "0 0 0", "0 0 1", LIMIT));
    assert_eq!(err(&text, None, "c"), ChainError::NoUniqueRoot { roots: vec!["a".into(), "b".into()] });
    assert_eq!(SerialChain::from_urdf_str(&text, Some("a"), "c").unwrap().dof(), 1);
}

#[test]
fn bad_numbers_name_joint_field_and_value() {
    let cases = [
        (two("nan 0 0", "0 0 1", LIMIT), "origin xyz"),
        (two("0 inf 0", "0 0 1", LIMIT), "origin xyz"),
        (two("0 0 1e4", "0 0 1", LIMIT), "origin xyz"),
        (two("0 0 0", "0 NaN 1", LIMIT), "axis xyz"),
        (two("0 0 0", "0 0 -1e300", LIMIT), "axis xyz"),
        (two("0 0 0", "0 0 1", r#"lower="-1e9" upper="1""#), "limit lower"),
        (two("0 0 0", "0 0 1", r#"lower="-1" upper="inf""#), "limit upper"),
        (two("0 0 0", "0 0 1", LIMIT).replace(r#"rpy="0 0 0""#, r#"rpy="0 -infinity 0""#), "origin rpy"),
    ];
    for (text, expected) in cases {
        match err(&text, None, "c") {
            ChainError::BadNumber { element, field, value, .. } => {
                assert_eq!(field, expected, "{text}");
                assert!(element == r#"joint "j2""# || element == r#"joint "j1""#, "{element}");
                assert!(!value.is_finite() || value.abs() > 1e3);
            }
            e => panic!("{text}: {e:?}"),
        }
    }
}

#[test]
fn zero_axes_and_bad_limits() {
    assert_eq!(
        err(&two("0 0 0", "0 0 0", LIMIT), None, "c"),
        ChainError::ZeroAxis { joint: "j2".into(), axis: [0.0; 3] }
    );
    assert_eq!(
        err(&two("0 0 0", "0 0 1", r#"lower="2" upper="1""#), None, "c"),
        ChainError::Limits { joint: r#"joint "j2""#.into(), lower: 2.0, upper: 1.0 }
    );
    let no_limit = robot(
        r#"<joint name="j" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/></joint>"#,
    );
    let e = err(&no_limit, None, "b");
    assert!(e.to_string().contains("missing <limit>"), "{e}");
}

#[test]
fn joint_counts_and_types() {
    let fixed = robot(r#"<joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint>"#);
    assert_eq!(err(&fixed, Some("a"), "b"), ChainError::Dof { count: 0, max: MAX_DOF });
    assert_eq!(err(&fixed, Some("a"), "a"), ChainError::Dof { count: 0, max: MAX_DOF });
    let long = |n: usize| {
        let links: String = (0..=n).map(|i| format!(r#"<link name="l{i}"/>"#)).collect();
        let joints: String = (0..n)
            .map(|i| {
                joint(&format!("j{i}"), &format!("l{i}"), &format!("l{}", i + 1), "0 0 0.01", "0 0 1", LIMIT)
            })
            .collect();
        format!(r#"<robot name="long">{links}{joints}</robot>"#)
    };
    assert_eq!(SerialChain::from_urdf_str(&long(100), None, "l100").unwrap().dof(), 100);
    assert_eq!(err(&long(101), None, "l101"), ChainError::Dof { count: 101, max: MAX_DOF });
    for kind in ["floating", "planar"] {
        let text =
            two("0 0 0", "0 0 1", LIMIT).replacen(r#"type="revolute""#, &format!(r#"type="{kind}""#), 1);
        assert_eq!(
            err(&text, None, "c"),
            ChainError::UnsupportedJoint { joint: "j1".into(), kind: kind.into() }
        );
        // Off the chain it does no harm.
        assert_eq!(SerialChain::from_urdf_str(&text, Some("b"), "c").unwrap().dof(), 1);
    }
}

#[test]
fn file_errors_name_the_file() {
    let dir = std::env::temp_dir().join(format!("kinematics-chain-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("missing.urdf");
    let e = SerialChain::from_urdf_file(&missing, None, "tool0").unwrap_err();
    assert!(
        matches!(&e, ChainError::File { path, source } if path.ends_with("missing.urdf") && matches!(**source, ChainError::Io { .. }))
    );
    let e = SerialChain::from_urdf_file(&dir, None, "tool0").unwrap_err();
    assert!(e.to_string().contains("not a regular file"), "{e}");
    let big = dir.join("big.urdf");
    std::fs::write(&big, vec![b' '; MAX_URDF_BYTES as usize + 1]).unwrap();
    let e = SerialChain::from_urdf_file(&big, None, "tool0").unwrap_err();
    assert!(
        matches!(&e, ChainError::File { source, .. } if matches!(**source, ChainError::TooLarge { .. })),
        "{e}"
    );
    let binary = dir.join("binary.urdf");
    std::fs::write(&binary, [0xff, 0xfe, 0x00]).unwrap();
    assert!(SerialChain::from_urdf_file(&binary, None, "tool0").unwrap_err().to_string().contains("UTF-8"));
    let bad = dir.join("bad.urdf");
    std::fs::write(&bad, two("0 0 0", "0 0 0", LIMIT)).unwrap();
    let e = SerialChain::from_urdf_file(&bad, None, "c").unwrap_err();
    assert!(e.to_string().starts_with(&bad.display().to_string()) && e.to_string().contains("j2"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
    let e = SerialChain::from_urdf_file(robot_file("ur5.urdf"), None, "nope").unwrap_err();
    assert!(e.to_string().contains("ur5.urdf") && e.to_string().contains("nope"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// A shipped file with a stretch replaced by arbitrary text reads or fails, never panics, and
    /// a chain that reads has finite poses.
    #[test]
    fn mangled_files_never_panic(start in 0.0..1.0f64, len in 0usize..40, junk in "[ -~]{0,12}") {
        let text = std::fs::read_to_string(robot_file("panda.urdf")).unwrap();
        let mut s = ((start * text.len() as f64) as usize).min(text.len());
        while !text.is_char_boundary(s) { s -= 1; }
        let mut e = (s + len).min(text.len());
        while !text.is_char_boundary(e) { e -= 1; }
        let mangled = format!("{}{junk}{}", &text[..s], &text[e..]);
        if let Ok(chain) = SerialChain::from_urdf_str(&mangled, None, "panda_link8") {
            let t = chain.forward(&vec![0.3; chain.dof()]);
            prop_assert!(t.to_homogeneous().iter().all(|x| x.is_finite()));
        }
    }
}
