//! Tests of the maps' flag for `-0.0` and of the dense update's skip of zero coefficients.

use super::*;
use nalgebra::{SMatrix, SVector, U1, U2};

/// Maps of `leaves` leaves with the values `value(leaf, i)`, outputs before matrices.
fn maps(leaves: usize, value: impl Fn(usize, usize) -> f64) -> LocalLinearMaps<U2, U1> {
    LocalLinearMaps::new(U2, U1, leaves, |leaf| {
        (SVector::from_fn(|i, _| value(leaf, i)), SMatrix::from_fn(|_, j| value(leaf, 1 + j)))
    })
}

/// Every value's bits, leaf by leaf.
fn bits(m: &LocalLinearMaps<U2, U1>) -> Vec<u64> {
    m.iter().flat_map(|(p, a)| [p[0], a[0], a[1]]).map(f64::to_bits).collect()
}

#[test]
fn a_negative_zero_is_found_where_it_is_made_and_kept_from_the_skip() {
    let plain = maps(3, |leaf, i| (leaf * 3 + i) as f64 * 0.1 + 0.05);
    assert!(!plain.negative_zero);
    assert!(!plain.clone().with_precision(Precision::F32).negative_zero);
    let zero = maps(3, |leaf, i| if (leaf, i) == (2, 0) { -0.0 } else { 0.5 });
    assert!(zero.negative_zero);
    // A value too small for f32 becomes -0.0 there.
    let tiny = maps(3, |leaf, i| if (leaf, i) == (1, 2) { -1e-60 } else { 0.5 });
    assert!(!tiny.negative_zero);
    assert!(tiny.with_precision(Precision::F32).negative_zero);
    // Equal values are equal maps, whatever the flag says.
    let mut same = maps(3, |_, _| 0.5);
    same.negative_zero = true;
    assert_eq!(same, maps(3, |_, _| 0.5));
}

#[test]
fn in_f32_a_leaf_whose_coefficient_is_zero_is_left_as_it_is_unless_it_holds_a_negative_zero() {
    let estimate = Estimate { phi: SVector::repeat(0.25), a: Some(SMatrix::repeat(0.75)) };
    // The last leaf's rate h is below f32's smallest coefficient.
    let outputs = NodeWeights::dense(vec![1.0, 0.5, 1e-30]);
    for zero in [false, true] {
        let value =
            |leaf: usize, i: usize| if zero && (leaf, i) == (2, 0) { -0.0 } else { 0.1 * (1 + i) as f64 };
        let mut m = maps(3, value).with_precision(Precision::F32);
        let before = bits(&m);
        m.adapt(&estimate, &outputs, 0.5);
        let after = bits(&m);
        assert_ne!(after[..6], before[..6], "the first two leaves move");
        if zero {
            // The full update: 0 (0.25 - -0.0) is +0.0, and -0.0 + +0.0 is +0.0.
            assert_eq!(after[6], 0.0f64.to_bits(), "-0.0 made +0.0 as the book's update does");
            assert_eq!(after[7..], before[7..]);
        } else {
            assert_eq!(after[6..], before[6..], "the third leaf is as it was");
        }
    }
}
