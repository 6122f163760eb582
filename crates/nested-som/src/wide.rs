//! The exact update's two dense loops over every node, the weights' move `w += rate h (x - w)`
//! and the neighbourhood products of a level (the outer product of its parents' products and
//! its own factors, and a lattice's products along its axes), and the search for the unit
//! nearest a 4-D input, compiled for the default target and, on x86-64, with AVX2 (the
//! weights' move one unit of a 4-D input a vector, four units a round; the search four units a
//! round) and AVX-512F (two units a vector, eight a round), the one used chosen at run time
//! (`VISUOMOTOR_KERNEL=portable` or `avx2` asks for that one, as for the output update of
//! `local-linear-map`).
//!
//! Every code computes every value with the same rounded operations in the same order (no
//! fused multiply-add, which Rust does not form by itself) and the search makes the scalar
//! search's choice, so the results are bit-identical on every CPU; the tests compare them.
//!
//! Why this file allows `unsafe`: calling a function compiled for a CPU feature the caller was
//! not compiled with is `unsafe` in Rust; each call here follows the run-time check that the
//! CPU has it. The vector loads and stores of the wide loops take pointers, each within the
//! slice it reads or writes (said at each).
#![allow(unsafe_code)]

use std::sync::OnceLock;

mod products;

pub(crate) use products::{expand, outer};
#[cfg(test)]
use products::{expand_with, outer_with};

/// The code the loops run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Code {
    /// The default target's.
    Portable,
    /// Compiled with AVX2.
    Avx2,
    /// The weights' move with AVX-512F (the products as with AVX2).
    Avx512,
}

/// The widest code the CPU has, or a narrower one `VISUOMOTOR_KERNEL` asks for (`portable`,
/// `avx2`). Decided once per process.
fn code() -> Code {
    static CODE: OnceLock<Code> = OnceLock::new();
    *CODE.get_or_init(|| {
        let asked = std::env::var("VISUOMOTOR_KERNEL").unwrap_or_default();
        let fastest = fastest();
        match asked.trim() {
            "portable" => Code::Portable,
            "avx2" if fastest != Code::Portable => Code::Avx2,
            _ => fastest,
        }
    })
}

/// The widest code the CPU has.
fn fastest() -> Code {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return Code::Avx512;
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            return Code::Avx2;
        }
    }
    Code::Portable
}

/// `w += rate h (x - w)` for every unit `w` (of `L` weights) with its factor `h`.
#[inline(always)]
fn blend_body<const L: usize>(weights: &mut [f64], x: &[f64; L], h: &[f64], rate: f64) {
    for (w, &h) in weights.chunks_exact_mut(L).zip(h) {
        let w: &mut [f64; L] = w.try_into().expect("chunks of L");
        let c = rate * h;
        for i in 0..L {
            w[i] += c * (x[i] - w[i]);
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn blend_avx2<const L: usize>(weights: &mut [f64], x: &[f64; L], h: &[f64], rate: f64) {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_permute4x64_pd, _mm256_set1_pd,
        _mm256_storeu_pd, _mm256_sub_pd,
    };
    if L != 4 {
        blend_body(weights, x, h, rate);
        return;
    }
    // One unit a vector, four units a round: `rate h` of four units in one product (each the
    // same rounded product as `rate * h`), then spread over the lanes unit by unit (the
    // compiler, left to itself, moves four units at a time through a transpose that costs
    // more than it saves).
    let units = h.len().min(weights.len() / 4);
    let rounds = units / 4;
    // SAFETY: `x` holds 4 values.
    let xv = unsafe { _mm256_loadu_pd(x.as_ptr()) };
    let r = _mm256_set1_pd(rate);
    let (w, h4) = (weights.as_mut_ptr(), h.as_ptr());
    for k in 0..rounds {
        // SAFETY: units 4k..4k + 4 have their factors in `h` and their weights in `weights`.
        unsafe {
            let c = _mm256_mul_pd(r, _mm256_loadu_pd(h4.add(4 * k)));
            // The same three roundings per weight as `blend_body`.
            let step = |at: *mut f64, c| {
                let v = _mm256_loadu_pd(at);
                _mm256_storeu_pd(at, _mm256_add_pd(v, _mm256_mul_pd(c, _mm256_sub_pd(xv, v))));
            };
            step(w.add(16 * k), _mm256_permute4x64_pd::<0x00>(c));
            step(w.add(16 * k + 4), _mm256_permute4x64_pd::<0x55>(c));
            step(w.add(16 * k + 8), _mm256_permute4x64_pd::<0xaa>(c));
            step(w.add(16 * k + 12), _mm256_permute4x64_pd::<0xff>(c));
        }
    }
    blend_body(&mut weights[16 * rounds..], x, &h[4 * rounds..units], rate);
}

/// As `blend_avx2`, two units of 4 weights a vector, four units a round: `rate h` of four
/// units at once (each the same rounded product as `rate * h`), spread over the eight lanes of
/// two units each.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn blend_avx512<const L: usize>(weights: &mut [f64], x: &[f64; L], h: &[f64], rate: f64) {
    use std::arch::x86_64::{
        _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm512_add_pd, _mm512_broadcast_f64x4,
        _mm512_castpd256_pd512, _mm512_loadu_pd, _mm512_mul_pd, _mm512_permutexvar_pd, _mm512_set_epi64,
        _mm512_storeu_pd, _mm512_sub_pd,
    };
    if L != 4 {
        blend_body(weights, x, h, rate);
        return;
    }
    let units = h.len().min(weights.len() / 4);
    let rounds = units / 4;
    // SAFETY: `x` holds 4 values.
    let xv = _mm512_broadcast_f64x4(unsafe { _mm256_loadu_pd(x.as_ptr()) });
    let r = _mm256_set1_pd(rate);
    let (low, high) = (_mm512_set_epi64(1, 1, 1, 1, 0, 0, 0, 0), _mm512_set_epi64(3, 3, 3, 3, 2, 2, 2, 2));
    let (w, h4) = (weights.as_mut_ptr(), h.as_ptr());
    for k in 0..rounds {
        // SAFETY: units 4k..4k + 4 have their factors in `h` and their weights in `weights`.
        unsafe {
            let c = _mm512_castpd256_pd512(_mm256_mul_pd(r, _mm256_loadu_pd(h4.add(4 * k))));
            for (half, lanes) in [(0, low), (1, high)] {
                let at = w.add(16 * k + 8 * half);
                let c = _mm512_permutexvar_pd(lanes, c);
                let v = _mm512_loadu_pd(at);
                _mm512_storeu_pd(at, _mm512_add_pd(v, _mm512_mul_pd(c, _mm512_sub_pd(xv, v))));
            }
        }
    }
    blend_body(&mut weights[16 * rounds..], x, &h[4 * rounds..units], rate);
}

/// The dense weight update of a level of `L`-D inputs: unit `i` moves by `rate h[i]`.
pub(crate) fn blend_dense<const L: usize>(weights: &mut [f64], x: &[f64; L], h: &[f64], rate: f64) {
    blend_with(code(), weights, x, h, rate);
}

fn blend_with<const L: usize>(code: Code, weights: &mut [f64], x: &[f64; L], h: &[f64], rate: f64) {
    #[cfg(target_arch = "x86_64")]
    match code {
        // SAFETY: `code` is `Avx512` only where the CPU has AVX-512F (`fastest()`).
        Code::Avx512 => return unsafe { blend_avx512(weights, x, h, rate) },
        // SAFETY: and `Avx2` only where it has AVX2.
        Code::Avx2 => return unsafe { blend_avx2(weights, x, h, rate) },
        Code::Portable => {}
    }
    let _ = code;
    blend_body(weights, x, h, rate);
}

/// The unit among `weights` (units of 4 values) nearest to `x`, and its squared distance, if
/// wide code runs and there are enough units for it to be faster: 16 for AVX-512 (eight units a
/// round), 8 for AVX2 (four a round; measured on a 9-unit sub-lattice under a 56-unit one, a
/// test trial of chapter 12, `cargo bench -p visuomotor-experiment --bench learner --
/// evaluation_trial`); `None` to have the caller search. See `nearest4_avx512`,
/// `nearest4_avx2`.
pub(crate) fn nearest4(weights: &[f64], x: &[f64; 4]) -> Option<(usize, f64)> {
    let code = code();
    let fewest = match code {
        Code::Avx512 => 16,
        _ => 8,
    };
    if weights.len() < fewest * 4 {
        return None;
    }
    nearest4_with(code, weights, x)
}

fn nearest4_with(code: Code, weights: &[f64], x: &[f64; 4]) -> Option<(usize, f64)> {
    #[cfg(target_arch = "x86_64")]
    match code {
        // SAFETY: `code` is `Avx512` only where the CPU has AVX-512F (`fastest()`).
        Code::Avx512 => return Some(unsafe { nearest4_avx512(weights, x) }),
        // SAFETY: and `Avx2` only where it has AVX2.
        Code::Avx2 => return Some(unsafe { nearest4_avx2(weights, x) }),
        Code::Portable => {}
    }
    let _ = (code, weights, x);
    None
}

/// The wide searches' last units, from unit `first` on, one by one: `best` (the nearest so
/// far) or a later unit strictly nearer, as in the scalar search.
fn rest_nearest(weights: &[f64], x: &[f64; 4], first: usize, mut best: (usize, f64)) -> (usize, f64) {
    for (unit, u) in weights.chunks_exact(4).enumerate().skip(first) {
        let d = crate::winner::distance2(x, u);
        if d < best.1 {
            best = (unit, d);
        }
    }
    best
}

/// As `nearest4_avx512`, four units a round: their squared differences from `x` (a vector a
/// unit) transposed into four vectors of one component of four units and summed
/// `((s0 + s1) + s2) + s3`, the scalar search's sums; each lane keeps its first strict minimum
/// and of the lanes' minima the least distance wins, the lowest index among equals.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn nearest4_avx2(weights: &[f64], x: &[f64; 4]) -> (usize, f64) {
    use std::arch::x86_64::{
        _CMP_LT_OQ, _mm256_add_pd, _mm256_blendv_pd, _mm256_cmp_pd, _mm256_loadu_pd, _mm256_mul_pd,
        _mm256_permute2f128_pd, _mm256_set_pd, _mm256_set1_pd, _mm256_storeu_pd, _mm256_sub_pd,
        _mm256_unpackhi_pd, _mm256_unpacklo_pd,
    };
    let units = weights.len() / 4;
    let rounds = units / 4;
    // SAFETY: `x` holds 4 values.
    let xv = unsafe { _mm256_loadu_pd(x.as_ptr()) };
    let mut best_d = _mm256_set1_pd(f64::INFINITY);
    // Unit indices as f64 (exact far beyond any lattice's size), moved by the same blend.
    let mut best_i = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
    let mut index = best_i;
    let four = _mm256_set1_pd(4.0);
    let w = weights.as_ptr();
    for k in 0..rounds {
        // SAFETY: units 4k..4k + 4 lie in `weights`.
        let [a, b, c, d] = std::array::from_fn(|q| unsafe {
            let diff = _mm256_sub_pd(xv, _mm256_loadu_pd(w.add(16 * k + 4 * q)));
            _mm256_mul_pd(diff, diff)
        });
        // [a0 b0 a2 b2], [a1 b1 a3 b3], and the same of c and d; then component j of a-d.
        let (ab0, ab1) = (_mm256_unpacklo_pd(a, b), _mm256_unpackhi_pd(a, b));
        let (cd0, cd1) = (_mm256_unpacklo_pd(c, d), _mm256_unpackhi_pd(c, d));
        let s0 = _mm256_permute2f128_pd::<0x20>(ab0, cd0);
        let s1 = _mm256_permute2f128_pd::<0x20>(ab1, cd1);
        let s2 = _mm256_permute2f128_pd::<0x31>(ab0, cd0);
        let s3 = _mm256_permute2f128_pd::<0x31>(ab1, cd1);
        let dist = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(s0, s1), s2), s3);
        let better = _mm256_cmp_pd::<_CMP_LT_OQ>(dist, best_d);
        best_d = _mm256_blendv_pd(best_d, dist, better);
        best_i = _mm256_blendv_pd(best_i, index, better);
        index = _mm256_add_pd(index, four);
    }
    let (mut ds, mut is) = ([0.0; 4], [0.0; 4]);
    // SAFETY: both hold 4 values.
    unsafe {
        _mm256_storeu_pd(ds.as_mut_ptr(), best_d);
        _mm256_storeu_pd(is.as_mut_ptr(), best_i);
    }
    // A lane's distance is never a NaN (one never wins); all infinite: the first unit stands,
    // as in the scalar search.
    let mut best = (0, f64::INFINITY);
    for (&d, &i) in ds.iter().zip(&is) {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let i = i as usize;
        if d < best.1 || (d == best.1 && d != f64::INFINITY && i < best.0) {
            best = (i, d);
        }
    }
    rest_nearest(weights, x, 4 * rounds, best)
}

/// The nearest of the units of 4 weights, eight units a round: their squared differences from
/// `x` turned from unit by unit into component by component (four vectors of eight units) and
/// summed `((s0 + s1) + s2) + s3`, the scalar search's order and roundings, so the distances
/// are its bits; each lane keeps its first strict minimum, and of the lanes' minima the least
/// distance wins, the lowest index among equals: the scalar search's choice (ties to the
/// earliest unit; a distance that is not a number never wins). The units past the last eight
/// are taken one by one.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn nearest4_avx512(weights: &[f64], x: &[f64; 4]) -> (usize, f64) {
    use std::arch::x86_64::{
        _CMP_EQ_OQ, _CMP_LT_OQ, _mm256_loadu_pd, _mm512_add_epi64, _mm512_add_pd, _mm512_broadcast_f64x4,
        _mm512_cmp_pd_mask, _mm512_loadu_pd, _mm512_mask_blend_epi64, _mm512_mask_blend_pd,
        _mm512_mask_reduce_min_epu64, _mm512_mul_pd, _mm512_permutex2var_pd, _mm512_reduce_min_pd,
        _mm512_set_epi64, _mm512_set1_epi64, _mm512_set1_pd, _mm512_sub_pd,
    };
    let units = weights.len() / 4;
    let rounds = units / 8;
    // SAFETY: `x` holds 4 values.
    let xv = _mm512_broadcast_f64x4(unsafe { _mm256_loadu_pd(x.as_ptr()) });
    // Component j of units 0-3 (first half) and j + 1 (second half), from two vectors of two
    // units each; then component j of units 0-7 from two such.
    let (lo, hi) = (_mm512_set_epi64(13, 9, 5, 1, 12, 8, 4, 0), _mm512_set_epi64(15, 11, 7, 3, 14, 10, 6, 2));
    let (first, second) =
        (_mm512_set_epi64(11, 10, 9, 8, 3, 2, 1, 0), _mm512_set_epi64(15, 14, 13, 12, 7, 6, 5, 4));
    let mut best_d = _mm512_set1_pd(f64::INFINITY);
    let mut best_i = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
    let mut index = best_i;
    let eight = _mm512_set1_epi64(8);
    let w = weights.as_ptr();
    for k in 0..rounds {
        // SAFETY: units 8k..8k + 8 lie in `weights`.
        let [a, b, c, d] = std::array::from_fn(|q| unsafe {
            let diff = _mm512_sub_pd(xv, _mm512_loadu_pd(w.add(32 * k + 8 * q)));
            _mm512_mul_pd(diff, diff)
        });
        let (ab_lo, ab_hi) = (_mm512_permutex2var_pd(a, lo, b), _mm512_permutex2var_pd(a, hi, b));
        let (cd_lo, cd_hi) = (_mm512_permutex2var_pd(c, lo, d), _mm512_permutex2var_pd(c, hi, d));
        let s0 = _mm512_permutex2var_pd(ab_lo, first, cd_lo);
        let s1 = _mm512_permutex2var_pd(ab_lo, second, cd_lo);
        let s2 = _mm512_permutex2var_pd(ab_hi, first, cd_hi);
        let s3 = _mm512_permutex2var_pd(ab_hi, second, cd_hi);
        let dist = _mm512_add_pd(_mm512_add_pd(_mm512_add_pd(s0, s1), s2), s3);
        let better = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(dist, best_d);
        best_d = _mm512_mask_blend_pd(better, best_d, dist);
        best_i = _mm512_mask_blend_epi64(better, best_i, index);
        index = _mm512_add_epi64(index, eight);
    }
    // A lane's distance is never a NaN (one never wins); all infinite: the first unit stands,
    // as in the scalar search.
    let least = _mm512_reduce_min_pd(best_d);
    let best = if least == f64::INFINITY {
        (0, f64::INFINITY)
    } else {
        let at = _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(best_d, _mm512_set1_pd(least));
        (_mm512_mask_reduce_min_epu64(at, best_i) as usize, least)
    };
    rest_nearest(weights, x, 8 * rounds, best)
}

#[cfg(test)]
mod tests;
