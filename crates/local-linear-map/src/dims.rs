//! The dimensions a controller is generic over: nalgebra's `Const<N>` for sizes fixed at
//! compile time (on the stack, the hot loops unrolled) or `Dyn` for sizes chosen at run time,
//! and the one bound that says the vectors and matrices of both can be allocated.

use nalgebra::allocator::Allocator;
use nalgebra::{Dim, U1};

/// The allocations a controller of `I` signal components and `O` joints needs: vectors of
/// `I` and of `O`, the `O x I` matrices, the `I x O` Jacobians and the rows of `I`.
///
/// An alias: it holds for nalgebra's `DefaultAllocator` and every pair of dimensions
/// (`Const<N>` or `Dyn`), so generic code writes one bound,
/// `where DefaultAllocator: Dims<I, O>`, and code over fixed sizes (`Learner<U8, U5>`)
/// writes none. It also says that the f64 vectors and matrices may be sent and shared
/// between threads (as they are for both kinds of dimension), so a generic learner is
/// `Send + Sync`.
pub trait Dims<I: Dim, O: Dim>:
    Allocator<I, Buffer<f64>: Send + Sync>
    + Allocator<O, Buffer<f64>: Send + Sync>
    + Allocator<O, I, Buffer<f64>: Send + Sync>
    + Allocator<I, O, Buffer<f64>: Send + Sync>
    + Allocator<U1, I, Buffer<f64>: Send + Sync>
{
}

impl<I: Dim, O: Dim, A> Dims<I, O> for A where
    A: Allocator<I, Buffer<f64>: Send + Sync>
        + Allocator<O, Buffer<f64>: Send + Sync>
        + Allocator<O, I, Buffer<f64>: Send + Sync>
        + Allocator<I, O, Buffer<f64>: Send + Sync>
        + Allocator<U1, I, Buffer<f64>: Send + Sync>
{
}
