//! The exact output update's inner loop (12.11), `v += c (target - v)` over every leaf's
//! outputs and matrix, compiled three times: for the default x86-64 target (SSE2, two values an
//! instruction), with AVX2 (four) and with AVX-512 (eight), the one used chosen at run time from
//! what the CPU has ([`Kernel::active`]; `VISUOMOTOR_KERNEL=portable|avx2|avx512` asks for one).
//!
//! Every kernel computes each value with the same three rounded operations in the same order
//! (subtract, multiply, add; never a fused multiply-add, which Rust does not form by itself), so
//! the results are **bit-identical** across kernels and so across machines; the tests run every
//! kernel the CPU has against the portable one.
//!
//! Why this file allows `unsafe`: calling a function compiled for CPU features the caller was not
//! compiled with is `unsafe` in Rust. Each such call here is preceded by the run-time check
//! that the CPU has the feature, so it is sound whatever kernel a caller asks for.
#![allow(unsafe_code)]

use std::ops::{AddAssign, Mul, Sub};
use std::sync::OnceLock;

use nalgebra::{DefaultAllocator, Dim, OVector, U1};

use crate::Dims;

/// A stored value: f64, or f32 for [`crate::Precision::F32`].
pub(crate) trait Value:
    nalgebra::Scalar + Copy + PartialEq + Sub<Output = Self> + Mul<Output = Self> + AddAssign
{
    /// Zero.
    const ZERO: Self;
    /// The value nearest `v`.
    fn from_f64(v: f64) -> Self;
    /// An update's coefficient `rate h` in this precision. In f32 one below
    /// [`F32_SMALLEST_COEFFICIENT`] is taken as zero: its change of a value is below that
    /// value's f32 precision unless the value lies within 2^-36 of zero (relative to its
    /// distance from the target), and it would make products below f32's smallest normal
    /// number, whose arithmetic is many times slower on x86 (late in training most leaves'
    /// coefficients are that small).
    fn coefficient(c: f64) -> Self;
    /// The value in f64 (exact).
    fn to_f64(self) -> f64;
    /// Whether [`Value::coefficient`] of `c` is zero, without converting it.
    fn is_zero_coefficient(c: f64) -> bool;
}

/// The smallest update coefficient applied in f32 storage, 2^-60.
pub(crate) const F32_SMALLEST_COEFFICIENT: f64 = 8.673_617_379_884_035e-19;

impl Value for f64 {
    const ZERO: Self = 0.0;
    fn from_f64(v: f64) -> Self {
        v
    }
    fn coefficient(c: f64) -> Self {
        c
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn is_zero_coefficient(c: f64) -> bool {
        c == 0.0
    }
}

impl Value for f32 {
    const ZERO: Self = 0.0;
    #[allow(clippy::cast_possible_truncation)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    #[allow(clippy::cast_possible_truncation)]
    fn coefficient(c: f64) -> Self {
        if c.abs() < F32_SMALLEST_COEFFICIENT { 0.0 } else { c as f32 }
    }
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    fn is_zero_coefficient(c: f64) -> bool {
        // A coefficient at or above 2^-60 in size is an f32 normal number, never zero.
        c.abs() < F32_SMALLEST_COEFFICIENT
    }
}

/// A compiled variant of the output update.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kernel {
    /// The default target's code (SSE2 on x86-64), on every CPU.
    Portable,
    /// 256-bit vectors (x86-64 with AVX2).
    Avx2,
    /// 512-bit vectors (x86-64 with AVX-512F).
    Avx512,
}

impl Kernel {
    /// Every kernel, fastest last.
    pub const ALL: [Kernel; 3] = [Kernel::Portable, Kernel::Avx2, Kernel::Avx512];

    /// Whether this CPU can run the kernel.
    #[must_use]
    pub fn is_available(self) -> bool {
        match self {
            Kernel::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The kernel's name, as `VISUOMOTOR_KERNEL` takes it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Portable => "portable",
            Kernel::Avx2 => "avx2",
            Kernel::Avx512 => "avx512",
        }
    }

    /// The fastest kernel this CPU has, or the one `VISUOMOTOR_KERNEL` names if the CPU has it
    /// (one it lacks falls back to the fastest it has); decided once per process.
    #[must_use]
    pub fn active() -> Kernel {
        static ACTIVE: OnceLock<Kernel> = OnceLock::new();
        *ACTIVE.get_or_init(|| {
            let fastest =
                Kernel::ALL.into_iter().rev().find(|k| k.is_available()).unwrap_or(Kernel::Portable);
            std::env::var("VISUOMOTOR_KERNEL")
                .ok()
                .and_then(|name| Kernel::ALL.into_iter().find(|k| k.name() == name.trim()))
                .filter(|k| k.is_available())
                .unwrap_or(fastest)
        })
    }
}

/// `v += c (target - v)`, element by element.
#[inline(always)]
pub(crate) fn blend<T: Value>(v: &mut [T], target: &[T], c: T) {
    for (vi, ti) in v.iter_mut().zip(target) {
        *vi += c * (*ti - *vi);
    }
}

/// The dense update: leaf `r` moves by `c = rate h_r` toward `phi_star` and, if given,
/// `a_star`; `phi` and `a` hold every leaf's `O` outputs and `O x I` matrix entries one leaf
/// after the other (for `Const` dimensions the chunk lengths are constants of the compiled
/// code, which unrolls each leaf's loops as it did over `SVector` and `SMatrix` arrays). With
/// `skip_zero` (no value is `-0.0`), a leaf whose coefficient is zero may be
/// left unread and unwritten: `v + 0 (t - v)` is `v` for every finite `v` but `-0.0`. In f32
/// that is every leaf whose `rate h` is below [`F32_SMALLEST_COEFFICIENT`], late in chapter
/// 12's training two leaves in three.
///
/// The leaves are skipped only when a quarter or more of them can be; then they are taken 64
/// at a time: a mask of those that move (one comparison a leaf, no conversion), and when a
/// quarter or more of the 64 stay, the runs of moving leaves found in the mask are each moved
/// by a loop without a branch; otherwise all 64 by the loop of [`dense_all`]. (A branch a leaf in that loop has the compiler vectorise it across leaves
/// with gathers and scatters, in f32 1.7 times slower; and the loop over runs is slower than
/// the plain one when there is little to skip.)
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn dense<T: Value, I: Dim, O: Dim>(
    (inputs, joints): (I, O),
    skip_zero: bool,
    phi: &mut [T],
    a: &mut [T],
    h: &[f64],
    phi_star: &[T],
    a_star: Option<&[T]>,
    rate: f64,
) {
    let (np, na) = (joints.value(), joints.value() * inputs.value());
    if np == 0 {
        return;
    }
    let dims = (inputs, joints);
    let n = h.len().min(phi.len() / np);
    let n = a.len().checked_div(na).map_or(n, |leaves| n.min(leaves));
    // A count first (the compiler vectorises it): in f64 there is almost never a zero to skip.
    let zero = |h: &&f64| T::is_zero_coefficient(rate * **h);
    if !skip_zero || 4 * h[..n].iter().filter(zero).count() < n {
        dense_all(dims, phi, a, h, phi_star, a_star, rate);
        return;
    }
    let mut first = 0;
    while first < n {
        let end = (first + 64).min(n);
        let len = end - first;
        let mut moving = 0u64;
        for (i, &h) in h[first..end].iter().enumerate() {
            moving |= u64::from(!T::is_zero_coefficient(rate * h)) << i;
        }
        if 4 * (len - moving.count_ones() as usize) < len {
            let (p, m) = (&mut phi[first * np..end * np], &mut a[first * na..end * na]);
            dense_all(dims, p, m, &h[first..end], phi_star, a_star, rate);
        } else {
            while moving != 0 {
                let start = moving.trailing_zeros() as usize;
                // The run ends at the first clear bit above `start` (64 if none).
                let run = (!(moving >> start)).trailing_zeros() as usize;
                let (from, to) = (first + start, first + start + run);
                let (p, m) = (&mut phi[from * np..to * np], &mut a[from * na..to * na]);
                dense_all(dims, p, m, &h[from..to], phi_star, a_star, rate);
                moving = if start + run >= 64 { 0 } else { moving & (u64::MAX << (start + run)) };
            }
        }
        first = end;
    }
}

/// Every leaf of `phi` and `a` (one leaf's `O` outputs, and `O x I` matrix entries, after
/// the other) moved (12.11) by `rate h_r`.
#[inline(always)]
fn dense_all<T: Value, I: Dim, O: Dim>(
    (inputs, joints): (I, O),
    phi: &mut [T],
    a: &mut [T],
    h: &[f64],
    phi_star: &[T],
    a_star: Option<&[T]>,
    rate: f64,
) {
    let (np, na) = (joints.value(), joints.value() * inputs.value());
    // The targets cut to their lengths, so that each leaf's loops have a length the compiler
    // knows for `Const` dimensions.
    let phi_star = &phi_star[..np];
    match a_star.filter(|_| na > 0) {
        Some(a_star) => {
            let a_star = &a_star[..na];
            for ((phi, a), &h) in phi.chunks_exact_mut(np).zip(a.chunks_exact_mut(na)).zip(h) {
                let c = T::coefficient(rate * h);
                blend(phi, phi_star, c);
                blend(a, a_star, c);
            }
        }
        None => {
            for (phi, &h) in phi.chunks_exact_mut(np).zip(h) {
                blend(phi, phi_star, T::coefficient(rate * h));
            }
        }
    }
}

/// `A v` for `A` the `O x I` matrix `a` (column-major, in its storage precision, widened
/// exactly), computed as nalgebra's `A * v` computes it for fixed sizes, column by column,
/// `y = A_0 v_0; y = A_j v_j + y` for `j = 1, 2, ...` (so the bits are the same), without its
/// general loops: inlined, each row's sums independent; for `Dyn` the same operations in the
/// same order, so fixed and run-time sizes give the same bits.
///
/// # Panics
/// If `a` holds fewer than `O I` values.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub(crate) fn mat_vec<T: Value, I: Dim, O: Dim>(a: &[T], v: &OVector<f64, I>, joints: O) -> OVector<f64, O>
where
    DefaultAllocator: Dims<I, O>,
{
    let mut y = OVector::<f64, O>::zeros_generic(joints, U1);
    let (no, ni) = (joints.value(), v.shape_generic().0.value());
    if ni == 0 {
        return y;
    }
    // Loops of constant length (for `Const`) over the column-major values, which the compiler
    // unrolls and vectorises whole (the iterator chain it was written as before kept a loop a
    // column).
    let a = &a[..no * ni];
    let v = &v.as_slice()[..ni];
    let ys = &mut y.as_mut_slice()[..no];
    for i in 0..no {
        ys[i] = a[i].to_f64() * v[0];
    }
    for j in 1..ni {
        let vj = v[j];
        for i in 0..no {
            // nalgebra adds `A_j v_j + y`; addition commutes exactly.
            ys[i] += a[j * no + i].to_f64() * vj;
        }
    }
    y
}

/// `dense` compiled with a CPU feature enabled: `with_feature!(name, "feature")`.
macro_rules! with_feature {
    ($name:ident, $feature:literal) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $feature)]
        #[allow(clippy::too_many_arguments)]
        fn $name<T: Value, I: Dim, O: Dim>(
            dims: (I, O),
            skip_zero: bool,
            phi: &mut [T],
            a: &mut [T],
            h: &[f64],
            phi_star: &[T],
            a_star: Option<&[T]>,
            rate: f64,
        ) {
            dense(dims, skip_zero, phi, a, h, phi_star, a_star, rate);
        }
    };
}

with_feature!(dense_avx2, "avx2");
with_feature!(dense_avx512, "avx512f");

/// The dense output update with `kernel` (the portable one if the CPU lacks it), over the
/// leaves' flat arrays of `dims = (I, O)` (see [`dense`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn adapt_dense<T: Value, I: Dim, O: Dim>(
    kernel: Kernel,
    dims: (I, O),
    skip_zero: bool,
    phi: &mut [T],
    a: &mut [T],
    h: &[f64],
    phi_star: &[T],
    a_star: Option<&[T]>,
    rate: f64,
) {
    match kernel {
        #[cfg(target_arch = "x86_64")]
        Kernel::Avx512 if std::arch::is_x86_feature_detected!("avx512f") => {
            // SAFETY: the CPU has AVX-512F, checked just above.
            unsafe { dense_avx512(dims, skip_zero, phi, a, h, phi_star, a_star, rate) }
        }
        #[cfg(target_arch = "x86_64")]
        Kernel::Avx2 if std::arch::is_x86_feature_detected!("avx2") => {
            // SAFETY: the CPU has AVX2, checked just above.
            unsafe { dense_avx2(dims, skip_zero, phi, a, h, phi_star, a_star, rate) }
        }
        _ => dense(dims, skip_zero, phi, a, h, phi_star, a_star, rate),
    }
}

#[cfg(test)]
mod tests;
