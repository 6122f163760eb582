//! Tests of the wide loops: every code the CPU has against the portable loops, bit for bit.

use super::*;
use crate::lattice::flush;

/// Values of many magnitudes and both signs, from a fixed generator.
fn values(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            (u - 0.5) * 10f64.powi(((s >> 3) % 9) as i32 - 4)
        })
        .collect()
}

#[test]
fn the_wide_loops_give_the_portable_bits() {
    let fastest = fastest();
    let has = fastest != Code::Portable;
    let codes: Vec<Code> = match fastest {
        Code::Avx512 => vec![Code::Avx2, Code::Avx512],
        Code::Avx2 => vec![Code::Avx2],
        Code::Portable => {
            eprintln!("no AVX2 on this CPU: only the portable loops run");
            vec![]
        }
    };
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for units in [0, 1, 3, 4, 5, 9, 56, 503, 504] {
        let h: Vec<f64> =
            (0..units).map(|i| (-(i as f64) * 0.37).exp() * 1e-300_f64.powf((i % 3) as f64 / 2.0)).collect();
        let x = [0.3, -1.7, 2e-3, 5.0];
        let start = values(4 * units, units as u64);
        let run = |code: Code| {
            let mut w = start.clone();
            blend_with(code, &mut w, &x, &h, 0.61);
            w
        };
        let portable = run(Code::Portable);
        for &code in &codes {
            assert_eq!(bits(&run(code)), bits(&portable), "blend of {units} units, {code:?}");
        }
        for n in [1, 4, 9, 10, 16, 17] {
            // Products that are subnormal (flushed), at the smallest normal number (kept), not
            // a number, infinite and signed zeros, among ordinary ones.
            let special = [1e-160, -3e-200, f64::MIN_POSITIVE, f64::NAN, f64::INFINITY, -0.0, 0.0];
            let mut parents = values(units, 7);
            for (p, &v) in parents.iter_mut().step_by(2).zip(special.iter().cycle()) {
                *p = v;
            }
            let mut f = values(n, 11);
            f[0] = 2e-150;
            if n > 4 {
                f[4] = 1.0;
            }
            let run = |wide: bool| {
                let mut out = vec![0.0; units * n];
                outer_with(wide, &mut out, &parents, &f);
                out
            };
            let portable = run(false);
            assert_eq!(bits(&run(has)), bits(&portable), "outer product of {units} x {n}");
            // The definition, product by product.
            let plain: Vec<f64> =
                parents.iter().flat_map(|&p| f.iter().map(move |&fl| flush(p * fl))).collect();
            assert_eq!(bits(&portable), bits(&plain), "outer product of {units} x {n}, by definition");
            assert!(portable.iter().all(|&v| !v.is_subnormal()), "subnormals flushed");
            // In place, from the parents at the front: the same products, in every code.
            for wide in [false, has] {
                let mut in_place = parents.clone();
                in_place.resize(units * n, -7.0);
                expand_with(wide, &mut in_place, units, &f);
                assert_eq!(
                    bits(&in_place[..units * n]),
                    bits(&portable),
                    "{units} x {n} in place, wide {wide}"
                );
            }
            if units >= 7 && n > 4 {
                // The smallest normal number kept (parent 4 times 1), and a NaN (parent 6).
                assert_eq!(portable[4 * n + 4], f64::MIN_POSITIVE);
                assert!(portable[6 * n + 1].is_nan());
            }
        }
    }
}

/// The scalar search's answer: the first unit at the least distance, summed in order.
fn nearest_by_scan(weights: &[f64], x: &[f64; 4]) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    for (unit, w) in weights.chunks_exact(4).enumerate() {
        let d = x.iter().zip(w).fold(0.0, |d, (a, b)| d + (a - b) * (a - b));
        if d < best.1 {
            best = (unit, d);
        }
    }
    best
}

#[test]
fn the_wide_nearest_search_gives_the_scalar_unit_and_distance() {
    let codes: Vec<Code> = match fastest() {
        Code::Avx512 => vec![Code::Avx2, Code::Avx512],
        Code::Avx2 => vec![Code::Avx2],
        Code::Portable => {
            eprintln!("no AVX2 on this CPU: the scalar search runs");
            assert_eq!(nearest4_with(Code::Portable, &values(8, 1), &[0.0; 4]), None);
            return;
        }
    };
    for units in [0, 1, 3, 4, 5, 7, 8, 9, 15, 16, 17, 56, 63, 504] {
        for seed in 0..4 {
            let mut w = values(4 * units, 31 * units as u64 + seed);
            let x = [0.1, -0.2, 0.05, 0.3];
            let check = |w: &[f64], x: &[f64; 4], what: &str| {
                let (j, e) = nearest_by_scan(w, x);
                for &code in &codes {
                    let (i, d) = nearest4_with(code, w, x).expect("the wide search runs");
                    assert_eq!(
                        (i, d.to_bits()),
                        (j, e.to_bits()),
                        "{units} units, seed {seed}, {code:?}: {what}"
                    );
                }
            };
            check(&w, &x, "random");
            if units >= 12 {
                // Ties in other lanes and rounds: the first unit wins.
                for u in [11, 3, units - 1] {
                    w.copy_within(4 * 2..4 * 3, 4 * u);
                }
                // Unit 2 at the input, and units 10 (its lane, the next round) and the last
                // as far: the least distance three times.
                w[8..12].copy_from_slice(&x);
                w.copy_within(8..12, 4 * 10);
                w.copy_within(8..12, 4 * (units - 1));
                // And unit 5, in a lane before unit 2's (AVX2) or the same round (AVX-512).
                w.copy_within(8..12, 4 * 5);
                check(&w, &x, "ties");
            }
            check(&w, &[f64::NAN, 0.0, 0.0, 0.0], "input not a number");
            check(&w, &[1e200, 0.0, 0.0, 0.0], "every distance infinite");
        }
    }
}
