//! Tests of the kernels: every kernel the CPU has against the portable one, the skip of zero
//! coefficients, the matrix-vector product's bits.

use super::*;
use nalgebra::{Const, Dyn, SMatrix, SVector};

/// [`adapt_dense`] over per-leaf 5-vectors and 5x8 matrices, through the flat arrays it takes.
#[allow(clippy::too_many_arguments)]
fn adapt_dense<T: Value>(
    kernel: Kernel,
    skip_zero: bool,
    phi: &mut [SVector<T, 5>],
    a: &mut [SMatrix<T, 5, 8>],
    h: &[f64],
    phi_star: &SVector<T, 5>,
    a_star: Option<&SMatrix<T, 5, 8>>,
    rate: f64,
) {
    let mut flat_phi: Vec<T> = phi.iter().flat_map(|p| p.iter().copied()).collect();
    let mut flat_a: Vec<T> = a.iter().flat_map(|m| m.iter().copied()).collect();
    let (mut dyn_phi, mut dyn_a) = (flat_phi.clone(), flat_a.clone());
    let (phi_star, a_star) = (phi_star.as_slice(), a_star.map(|m| m.as_slice()));
    let fixed = (Const::<8>, Const::<5>);
    super::adapt_dense(kernel, fixed, skip_zero, &mut flat_phi, &mut flat_a, h, phi_star, a_star, rate);
    // The same update over run-time dimensions gives the same bits.
    let dynamic = (Dyn(8), Dyn(5));
    super::adapt_dense(kernel, dynamic, skip_zero, &mut dyn_phi, &mut dyn_a, h, phi_star, a_star, rate);
    let bits = |v: &[T]| v.iter().map(|x| x.to_f64().to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&flat_phi), bits(&dyn_phi), "Dyn outputs");
    assert_eq!(bits(&flat_a), bits(&dyn_a), "Dyn matrices");
    for (p, f) in phi.iter_mut().zip(flat_phi.chunks_exact(5)) {
        p.copy_from_slice(f);
    }
    for (m, f) in a.iter_mut().zip(flat_a.chunks_exact(40)) {
        m.copy_from_slice(f);
    }
}

/// `A v` through [`mat_vec`] of fixed dimensions.
fn mat_vec<T: Value, const I: usize, const O: usize>(
    a: &SMatrix<T, O, I>,
    v: &SVector<f64, I>,
) -> SVector<f64, O> {
    let fixed = super::mat_vec(a.as_slice(), v, Const::<O>);
    let dynamic = super::mat_vec(a.as_slice(), &nalgebra::DVector::from_column_slice(v.as_slice()), Dyn(O));
    assert_eq!(fixed.as_slice(), dynamic.as_slice(), "Dyn gives the bits of Const");
    fixed
}

/// Values of every magnitude and sign, and rates down to subnormal products.
fn maps(leaves: usize, seed: u64) -> (Vec<SVector<f64, 5>>, Vec<SMatrix<f64, 5, 8>>, Vec<f64>) {
    let mut s = seed;
    let mut next = || {
        s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        let u = (s >> 11) as f64 / (1u64 << 53) as f64;
        (u - 0.5) * 10f64.powi(((s >> 3) % 13) as i32 - 6)
    };
    let phi = (0..leaves).map(|_| SVector::from_fn(|_, _| next())).collect();
    let a = (0..leaves).map(|_| SMatrix::from_fn(|_, _| next())).collect();
    let h = (0..leaves).map(|i| (-(i as f64) * 0.7).exp()).collect();
    (phi, a, h)
}

#[test]
fn every_kernel_the_cpu_has_gives_the_portable_bits() {
    for leaves in [0, 1, 3, 7, 56, 504] {
        let (phi0, a0, h) = maps(leaves, leaves as u64);
        let phi_star = SVector::<f64, 5>::from_fn(|i, _| i as f64 * 0.3 - 0.7);
        let a_star = SMatrix::<f64, 5, 8>::from_fn(|i, j| (i * 8 + j) as f64 * 1e-2 - 0.1);
        for with_a in [true, false] {
            let run = |k: Kernel| {
                let (mut phi, mut a) = (phi0.clone(), a0.clone());
                adapt_dense(k, true, &mut phi, &mut a, &h, &phi_star, with_a.then_some(&a_star), 0.37);
                (phi, a)
            };
            let want = run(Kernel::Portable);
            let run32 = |k: Kernel| {
                let mut phi: Vec<SVector<f32, 5>> = phi0.iter().map(|p| p.cast()).collect();
                let mut a: Vec<SMatrix<f32, 5, 8>> = a0.iter().map(|m| m.cast()).collect();
                let (ps, ast) = (phi_star.cast::<f32>(), a_star.cast::<f32>());
                adapt_dense(k, true, &mut phi, &mut a, &h, &ps, with_a.then_some(&ast), 0.37);
                let bits: Vec<u32> = phi
                    .iter()
                    .flat_map(|p| p.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
                    .chain(a.iter().flat_map(|m| m.iter().map(|x| x.to_bits()).collect::<Vec<_>>()))
                    .collect();
                bits
            };
            let want32 = run32(Kernel::Portable);
            for k in Kernel::ALL.into_iter().filter(|k| k.is_available()) {
                let got = run(k);
                let bits = |v: &(Vec<SVector<f64, 5>>, Vec<SMatrix<f64, 5, 8>>)| -> Vec<u64> {
                    v.0.iter()
                        .flat_map(|p| p.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
                        .chain(v.1.iter().flat_map(|m| m.iter().map(|x| x.to_bits()).collect::<Vec<_>>()))
                        .collect()
                };
                assert_eq!(bits(&got), bits(&want), "{} at {leaves} leaves", k.name());
                assert_eq!(run32(k), want32, "{} in f32 at {leaves} leaves", k.name());
            }
        }
    }
}

#[test]
fn skipping_zero_coefficients_changes_no_bit_but_that_of_a_negative_zero() {
    let (phi0, a0, h) = maps(504, 9);
    // Coefficients from 1 down to far below f32's smallest (zero in f32), and exact zeros
    // for two leaves in three (so that f64 too takes the runs of moving leaves).
    let h: Vec<f64> = h.iter().enumerate().map(|(i, &h)| if i % 3 != 0 { 0.0 } else { h }).collect();
    let phi_star = SVector::<f64, 5>::from_fn(|i, _| i as f64 * 0.3 - 0.7);
    let a_star = SMatrix::<f64, 5, 8>::from_fn(|i, j| (i * 8 + j) as f64 * 1e-2 - 0.1);
    let run64 = |k: Kernel, skip: bool, phi0: &[SVector<f64, 5>]| {
        let (mut phi, mut a) = (phi0.to_vec(), a0.clone());
        adapt_dense(k, skip, &mut phi, &mut a, &h, &phi_star, Some(&a_star), 0.37);
        let bits: Vec<u64> =
            phi.iter().flat_map(|p| p.iter().map(|x| x.to_bits()).collect::<Vec<_>>()).collect();
        (bits, a.iter().flat_map(|m| m.iter().map(|x| x.to_bits()).collect::<Vec<_>>()).collect::<Vec<_>>())
    };
    let run32 = |k: Kernel, skip: bool, phi0: &[SVector<f64, 5>]| {
        let mut phi: Vec<SVector<f32, 5>> = phi0.iter().map(|p| p.cast()).collect();
        let mut a: Vec<SMatrix<f32, 5, 8>> = a0.iter().map(|m| m.cast()).collect();
        let (ps, ast) = (phi_star.cast::<f32>(), a_star.cast::<f32>());
        adapt_dense(k, skip, &mut phi, &mut a, &h, &ps, Some(&ast), 0.37);
        let bits: Vec<u32> =
            phi.iter().flat_map(|p| p.iter().map(|x| x.to_bits()).collect::<Vec<_>>()).collect();
        (bits, a.iter().flat_map(|m| m.iter().map(|x| x.to_bits()).collect::<Vec<_>>()).collect::<Vec<_>>())
    };
    let skipped = h.iter().filter(|&&h| f32::coefficient(0.37 * h) == 0.0).count();
    assert!(skipped > 400, "most leaves' f32 coefficients are zero ({skipped})");
    for k in Kernel::ALL.into_iter().filter(|k| k.is_available()) {
        assert_eq!(run64(k, true, &phi0), run64(k, false, &phi0), "{} in f64", k.name());
        assert_eq!(run32(k, true, &phi0), run32(k, false, &phi0), "{} in f32", k.name());
    }
    // A -0.0 where the coefficient is zero: the full update makes it +0.0, which is why
    // the maps skip only when they hold no -0.0.
    let mut with_zero = phi0.clone();
    with_zero[500][3] = -0.0; // its target is 0.2, so 0 (t - v) is +0.0
    let (bits, _) = run32(Kernel::Portable, false, &with_zero);
    assert_eq!(f32::from_bits(bits[500 * 5 + 3]).to_bits(), 0.0f32.to_bits(), "-0.0 became +0.0");
    let (bits, _) = run32(Kernel::Portable, true, &with_zero);
    assert_eq!(f32::from_bits(bits[500 * 5 + 3]).to_bits(), (-0.0f32).to_bits(), "skipped: kept");
}

#[test]
fn the_zero_test_is_the_coefficients_and_runs_of_any_shape_give_the_full_updates_bits() {
    let small = F32_SMALLEST_COEFFICIENT;
    for c in [0.0, -0.0, small, -small, small * (1.0 - 1e-16), 1e-300, 1.0, f64::INFINITY, f64::NAN] {
        assert_eq!(f64::is_zero_coefficient(c), f64::coefficient(c) == 0.0, "f64 {c:e}");
        assert_eq!(f32::is_zero_coefficient(c), f32::coefficient(c) == 0.0, "f32 {c:e}");
    }
    let phi_star = SVector::<f64, 5>::from_fn(|i, _| i as f64 * 0.3 - 0.7);
    let a_star = SMatrix::<f64, 5, 8>::from_fn(|i, j| (i * 8 + j) as f64 * 1e-2 - 0.1);
    // Which leaves move: none, all, runs across the 64-leaf blocks' borders, a moving leaf at
    // each end, scattered leaves; over leaf counts around the block size.
    type Moves = fn(usize) -> bool;
    let patterns: [(&str, Moves); 5] = [
        ("none", |_| false),
        ("all", |_| true),
        ("runs of 50", |i| (i / 50) % 2 == 0),
        ("ends", |i| i == 0 || i % 64 == 63),
        ("scattered", |i| (i * 37) % 11 < 3),
    ];
    for leaves in [1, 63, 64, 65, 128, 200, 504] {
        let (phi0, a0, _) = maps(leaves, 100 + leaves as u64);
        for (name, moves) in patterns {
            let h: Vec<f64> =
                (0..leaves).map(|i| if moves(i) { 0.5 + 1e-3 * i as f64 } else { 0.0 }).collect();
            let run = |k: Kernel, skip: bool| {
                let (mut phi, mut a) = (phi0.clone(), a0.clone());
                adapt_dense(k, skip, &mut phi, &mut a, &h, &phi_star, Some(&a_star), 0.37);
                let bits = phi.iter().flat_map(|p| p.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
                bits.chain(a.iter().flat_map(|m| m.iter().map(|x| x.to_bits()).collect::<Vec<_>>()))
                    .collect::<Vec<u64>>()
            };
            let want = run(Kernel::Portable, false);
            for k in Kernel::ALL.into_iter().filter(|k| k.is_available()) {
                assert!(run(k, true) == want, "{} with {leaves} leaves, {name}", k.name());
            }
        }
    }
}

#[test]
fn the_matrix_vector_product_has_nalgebras_bits() {
    let (phi, a, _) = maps(64, 5);
    for (m, p) in a.iter().zip(&phi) {
        let v = SVector::<f64, 8>::from_fn(|i, _| p[i % 5] * (i as f64 - 3.5));
        let bits = |y: SVector<f64, 5>| y.map(f64::to_bits);
        assert_eq!(bits(mat_vec(m, &v)), bits(m * v));
        let m32 = m.cast::<f32>();
        assert_eq!(bits(mat_vec(&m32, &v)), bits(m32.cast::<f64>() * v), "f32 widened");
    }
    let one = SMatrix::<f64, 3, 1>::new(-0.0, 2.0, f64::MIN_POSITIVE);
    let v = SVector::<f64, 1>::new(-1.5);
    assert_eq!(mat_vec(&one, &v).map(f64::to_bits), (one * v).map(f64::to_bits));
    let none = SMatrix::<f64, 2, 0>::zeros();
    assert_eq!(mat_vec(&none, &SVector::<f64, 0>::zeros()), SVector::<f64, 2>::zeros());
}

#[test]
fn the_portable_kernel_is_always_there_and_names_round_trip() {
    assert!(Kernel::Portable.is_available());
    assert!(Kernel::active().is_available());
    for k in Kernel::ALL {
        assert_eq!(Kernel::ALL.into_iter().find(|j| j.name() == k.name()), Some(k));
    }
}
