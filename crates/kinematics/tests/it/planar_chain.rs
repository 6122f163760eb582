//! The N-link planar chain: conventions, Jacobian against central differences, limits, serde
//! and construction errors.

use kinematics::{ChainError, MAX_DOF, PlanarChain, PlanarChainSpec};
use nalgebra::{DMatrix, Point2};
use proptest::prelude::*;

/// A chain of 1 to 12 links with a posture.
fn chain_and_posture() -> impl Strategy<Value = (PlanarChain, Vec<f64>)> {
    prop::collection::vec((0.05..2.0f64, -3.2..3.2f64), 1..=12).prop_map(|v| {
        let (links, q): (Vec<f64>, Vec<f64>) = v.into_iter().unzip();
        (PlanarChain::new(links, None).expect("valid lengths"), q)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn jacobian_matches_central_differences((chain, q) in chain_and_posture()) {
        let jac = chain.jacobian(&q);
        let h = 1e-6;
        let mut numeric = DMatrix::zeros(2, chain.len());
        for i in 0..chain.len() {
            let (mut plus, mut minus) = (q.clone(), q.clone());
            plus[i] += h;
            minus[i] -= h;
            let d = (chain.hand(&plus) - chain.hand(&minus)) / (2.0 * h);
            numeric[(0, i)] = d.x;
            numeric[(1, i)] = d.y;
        }
        prop_assert!((&jac - &numeric).amax() < 1e-7 * chain.reach().max(1.0), "{jac} vs {numeric}");
    }

    #[test]
    fn joints_end_at_the_hand_and_keep_link_lengths((chain, q) in chain_and_posture()) {
        let points = chain.joints(&q);
        prop_assert_eq!(points.len(), chain.len() + 1);
        prop_assert_eq!(points[0], Point2::origin());
        prop_assert!((points[chain.len()] - chain.hand(&q)).norm() < 1e-12);
        for (w, &l) in points.windows(2).zip(chain.links()) {
            prop_assert!(((w[1] - w[0]).norm() - l).abs() < 1e-12);
        }
        prop_assert!(chain.hand(&q).coords.norm() <= chain.reach() + 1e-12);
    }
}

#[test]
fn angle_zero_points_up_and_positive_turns_counter_clockwise() {
    let chain = PlanarChain::new(vec![1.0, 0.5], None).unwrap();
    assert!((chain.hand(&[0.0, 0.0]) - Point2::new(0.0, 1.5)).norm() < 1e-15);
    let q = [std::f64::consts::FRAC_PI_2, 0.0];
    assert!((chain.hand(&q) - Point2::new(-1.5, 0.0)).norm() < 1e-15);
    // The second angle is relative to the first link.
    let q = [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2];
    assert!((chain.hand(&q) - Point2::new(-1.0, 0.5)).norm() < 1e-15);
    assert_eq!(chain.reach(), 1.5);
    assert_eq!(chain.len(), 2);
    let mut jac = [0.0; 4];
    chain.jacobian_into(&[0.0, 0.0], &mut jac);
    assert_eq!(jac, [-1.5, 0.0, -0.5, 0.0]);
}

#[test]
fn clamp_keeps_angles_within_limits() {
    let chain =
        PlanarChain::new(vec![1.0, 1.0, 1.0], Some(vec![(-1.0, 1.0), (0.0, 2.0), (-3.0, -2.0)])).unwrap();
    let mut q = [5.0, -1.0, -2.5];
    assert!(!chain.within_limits(&q));
    chain.clamp(&mut q);
    assert_eq!(q, [1.0, 0.0, -2.5]);
    assert!(chain.within_limits(&q));
    let free = PlanarChain::new(vec![1.0], None).unwrap();
    let mut q = [1e6];
    free.clamp(&mut q);
    assert_eq!(q, [1e6]);
    assert_eq!(free.limits(), &[(f64::NEG_INFINITY, f64::INFINITY)]);
}

#[test]
fn serde_form_round_trips_and_is_checked() {
    let chain = PlanarChain::new(vec![1.0, 2.0], Some(vec![(-1.0, 1.0), (-2.0, 2.0)])).unwrap();
    let text = serde_json::to_string(&chain).unwrap();
    assert_eq!(text, r#"{"links":[1.0,2.0],"limits":[[-1.0,1.0],[-2.0,2.0]]}"#);
    assert_eq!(serde_json::from_str::<PlanarChain>(&text).unwrap(), chain);
    let free: PlanarChain = serde_json::from_str(r#"{"links":[0.5]}"#).unwrap();
    assert!(!free.is_bounded());
    let err = serde_json::from_str::<PlanarChain>(r#"{"links":[0.5, -1]}"#).unwrap_err();
    assert!(err.to_string().contains("link 1: length = -1"), "{err}");
    assert!(serde_json::from_str::<PlanarChainSpec>(r#"{"links":[1], "extra": 1}"#).is_err());
    let spec = PlanarChainSpec { links: vec![1.0], limits: None };
    assert_eq!(spec.check().unwrap().len(), 1);
}

#[test]
fn invalid_chains_are_errors() {
    let err = |links: Vec<f64>, limits: Option<Vec<(f64, f64)>>| PlanarChain::new(links, limits).unwrap_err();
    assert_eq!(err(vec![], None), ChainError::Dof { count: 0, max: MAX_DOF });
    assert_eq!(err(vec![1.0; 101], None), ChainError::Dof { count: 101, max: MAX_DOF });
    assert!(PlanarChain::new(vec![1.0; 100], None).is_ok());
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e4] {
        match err(vec![1.0, bad], None) {
            ChainError::BadNumber { element, field: "length", value, .. } => {
                assert_eq!(element, "link 1");
                assert!(value.is_nan() && bad.is_nan() || value == bad);
            }
            e => panic!("{e:?}"),
        }
    }
    assert_eq!(err(vec![1.0, 1.0], Some(vec![(0.0, 1.0)])), ChainError::LimitCount { expected: 2, found: 1 });
    assert_eq!(
        err(vec![1.0], Some(vec![(1.0, -1.0)])),
        ChainError::Limits { joint: "joint 0".into(), lower: 1.0, upper: -1.0 }
    );
    assert_eq!(
        err(vec![1.0], Some(vec![(1.0, 1.0)])).to_string(),
        "joint 0: limit lower = 1 must be below upper = 1"
    );
    assert!(matches!(
        err(vec![1.0], Some(vec![(f64::NEG_INFINITY, 1.0)])),
        ChainError::BadNumber { field: "limit low", .. }
    ));
}

#[test]
#[should_panic(expected = "one joint angle per link")]
fn wrong_posture_length_is_misuse() {
    let _ = PlanarChain::new(vec![1.0, 1.0], None).unwrap().hand(&[0.0]);
}
