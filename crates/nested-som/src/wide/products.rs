//! The neighbourhood products' loops: a level's outer product of its parents' products and
//! its own factors, and a lattice's products along its axes in place, by loops of constant
//! length where the length is at most 16, compiled for the default target and, on x86-64, with
//! AVX2 (the same products; see the module above for the choice of code).
//!
//! Why this file allows `unsafe`: as the module above, calls of functions compiled for AVX2
//! after the run-time check that the CPU has it.
#![allow(unsafe_code)]

use super::{Code, code};
use crate::lattice::flush;

/// A loop over rows of `n` values whose body the compiler is to see with `n` constant.
trait Rows {
    /// The loop, rows of `n`; inlined (`#[inline(always)]`) into each arm of [`constant_len`].
    fn run(self, n: usize);
}

/// Runs `rows` with `n`, as a constant for `n` up to 16 (every sub-lattice of up to 4 x 4
/// units, every lattice side up to 16): the loop is inlined into each arm, so it has a constant
/// length, which the compiler unrolls and vectorises whole (about 16 instructions a parent
/// with chapter 12's nine factors, against about 34 for the loop of run-time length).
#[inline(always)]
fn constant_len(n: usize, rows: impl Rows) {
    match n {
        0 => {}
        1 => rows.run(1),
        2 => rows.run(2),
        3 => rows.run(3),
        4 => rows.run(4),
        5 => rows.run(5),
        6 => rows.run(6),
        7 => rows.run(7),
        8 => rows.run(8),
        9 => rows.run(9),
        10 => rows.run(10),
        11 => rows.run(11),
        12 => rows.run(12),
        13 => rows.run(13),
        14 => rows.run(14),
        15 => rows.run(15),
        16 => rows.run(16),
        n => rows.run(n),
    }
}

/// `out[p * n + j] = flush(parents[p] * f[j])`, `n = f.len()`.
struct Outer<'a> {
    out: &'a mut [f64],
    parents: &'a [f64],
    f: &'a [f64],
}

impl Rows for Outer<'_> {
    #[inline(always)]
    fn run(self, n: usize) {
        for (out, &h) in self.out.chunks_exact_mut(n).zip(self.parents) {
            for (o, &fl) in out.iter_mut().zip(&self.f[..n]) {
                *o = flush(h * fl);
            }
        }
    }
}

/// The outer product of `out[..m]` and `f` in place: `out[p * n + j] = flush(out[p] * f[j])`
/// for `p < m`, `n = f.len()`, parent by parent from the last (row `p` starts at or after
/// `p`, so it overwrites only parents already done, and its own after reading it).
struct Expand<'a> {
    out: &'a mut [f64],
    m: usize,
    f: &'a [f64],
}

impl Rows for Expand<'_> {
    #[inline(always)]
    fn run(self, n: usize) {
        let out = &mut self.out[..self.m * n];
        for p in (0..self.m).rev() {
            let h = out[p];
            for (o, &fl) in out[p * n..(p + 1) * n].iter_mut().zip(&self.f[..n]) {
                *o = flush(h * fl);
            }
        }
    }
}

#[inline(always)]
fn outer_body(out: &mut [f64], parents: &[f64], f: &[f64]) {
    constant_len(f.len(), Outer { out, parents, f });
}

#[inline(always)]
fn expand_body(out: &mut [f64], m: usize, f: &[f64]) {
    constant_len(f.len(), Expand { out, m, f });
}

/// A level's neighbourhood products from its parents' and its own factors `f`: `out` has
/// `parents.len() * f.len()` values, parent by parent.
pub(crate) fn outer(out: &mut [f64], parents: &[f64], f: &[f64]) {
    outer_with(code() != Code::Portable, out, parents, f);
}

pub(super) fn outer_with(wide: bool, out: &mut [f64], parents: &[f64], f: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    if wide {
        // SAFETY: as in `blend_with`.
        unsafe { outer_avx2(out, parents, f) };
        return;
    }
    let _ = wide;
    outer_body(out, parents, f);
}

/// A lattice's products along one more axis, in place: the first `m` values of `out` (the
/// products along the axes before) become the `m * f.len()` products with this axis' factors
/// `f`, as [`outer`] would make them from a copy.
///
/// # Panics
/// If `out` has fewer than `m * f.len()` values.
pub(crate) fn expand(out: &mut [f64], m: usize, f: &[f64]) {
    expand_with(code() != Code::Portable, out, m, f);
}

pub(super) fn expand_with(wide: bool, out: &mut [f64], m: usize, f: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    if wide {
        // SAFETY: as in `blend_with`.
        unsafe { expand_avx2(out, m, f) };
        return;
    }
    let _ = wide;
    expand_body(out, m, f);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn outer_avx2(out: &mut [f64], parents: &[f64], f: &[f64]) {
    outer_body(out, parents, f);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn expand_avx2(out: &mut [f64], m: usize, f: &[f64]) {
    expand_body(out, m, f);
}
