//! The chains' hot paths do not allocate: a counting global allocator (per thread, so that
//! tests running beside it do not count) sees no allocation during them.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use kinematics::{PlanarChain, SerialChain};
use nalgebra::{Point2, Vector3};

use crate::chain::robot_file;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn hot_paths_do_not_allocate() {
    let planar = PlanarChain::new(vec![0.3; 10], Some(vec![(-2.0, 2.0); 10])).unwrap();
    let mut q = vec![0.4; 10];
    let mut jac = vec![0.0; 20];
    let mut points = vec![Point2::origin(); 11];
    let n = allocations_during(|| {
        std::hint::black_box(planar.hand(&q));
        planar.jacobian_into(&q, &mut jac);
        planar.joint_points_into(&q, &mut points);
        planar.clamp(&mut q);
    });
    assert_eq!(n, 0, "planar chain");
    let chain = SerialChain::from_urdf_file(robot_file("panda.urdf"), None, "panda_hand_tcp").unwrap();
    let q = vec![0.2; 7];
    let mut jac = vec![0.0; 42];
    let n = allocations_during(|| {
        std::hint::black_box(chain.forward(&q));
        std::hint::black_box(chain.tool_point_and_axis(&q, Vector3::x(), Vector3::z()));
        std::hint::black_box(chain.jacobian_into(&q, Vector3::x(), Vector3::z(), &mut jac));
    });
    assert_eq!(n, 0, "serial chain");
}
