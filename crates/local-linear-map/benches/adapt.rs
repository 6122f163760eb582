//! The exact output update (12.11) of every leaf's 5x8 matrix and 5-vector, against the number
//! of leaves: its throughput in bytes (each step reads and writes every value once) shows the
//! cache level the arrays live in. 504 leaves is chapter 12's net; 11,200 the large net.
//!
//! Run with `cargo bench -p local-linear-map --bench adapt`.

use divan::counter::BytesCount;
use divan::{Bencher, black_box};
use local_linear_map::{Estimate, Kernel, LocalLinearMaps};
use nalgebra::{SMatrix, SVector, U5, U8};
use nested_som::NodeWeights;

fn main() {
    divan::main();
}

/// `leaves` maps, an estimate, dense output weights (every leaf takes part, as in the exact
/// update) and the bytes an update reads and writes.
fn setup(leaves: usize) -> (LocalLinearMaps<U8, U5>, Estimate<U8, U5>, NodeWeights, BytesCount) {
    let maps =
        LocalLinearMaps::new(U8, U5, leaves, |i| (SVector::repeat(i as f64 * 1e-3), SMatrix::repeat(0.1)));
    let estimate = Estimate { phi: SVector::repeat(0.5), a: Some(SMatrix::repeat(0.2)) };
    let outputs = NodeWeights::dense((0..leaves).map(|i| (-(i as f64) * 1e-3).exp()).collect());
    let bytes = BytesCount::new(2 * leaves * (5 + 40) * std::mem::size_of::<f64>());
    (maps, estimate, outputs, bytes)
}

#[divan::bench(args = [56, 504, 2000, 11_200])]
fn adapt_dense(bencher: Bencher, leaves: usize) {
    let (mut maps, estimate, outputs, bytes) = setup(leaves);
    bencher.counter(bytes).bench_local(|| {
        maps.adapt(black_box(&estimate), &outputs, 0.5);
    });
    black_box(maps.phi(0));
}

/// The same update with each kernel the CPU has, from L1 (56 leaves) and L2 (504, 2000): a
/// kernel twice as wide that is not faster per value means the update waits on memory, not on
/// arithmetic.
#[divan::bench(args = [56, 504, 2000], consts = [0, 1, 2])]
fn kernel<const K: usize>(bencher: Bencher, leaves: usize) {
    let kernel = Kernel::ALL[K];
    let (mut maps, estimate, outputs, bytes) = setup(leaves);
    if !kernel.is_available() {
        eprintln!("{}: not on this CPU (the portable kernel runs instead)", kernel.name());
    }
    bencher.counter(bytes).bench_local(|| {
        maps.adapt_with(kernel, black_box(&estimate), &outputs, 0.5);
    });
    black_box(maps.phi(0));
}

/// The exact update with the arrays stored in f32 (half the bytes).
#[divan::bench(args = [56, 504, 2000])]
fn adapt_dense_f32(bencher: Bencher, leaves: usize) {
    let (maps, estimate, outputs, bytes) = setup(leaves);
    let mut maps = maps.with_precision(local_linear_map::Precision::F32);
    let _ = bytes;
    bencher.counter(BytesCount::new(leaves * (5 + 40) * std::mem::size_of::<f64>())).bench_local(|| {
        maps.adapt(black_box(&estimate), &outputs, 0.5);
    });
    black_box(maps.phi(0));
}
