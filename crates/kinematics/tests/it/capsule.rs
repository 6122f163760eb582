//! Capsule distances against hand-computed cases and against sampled points, and capsule
//! overlap at the sum of the radii.

use kinematics::{Capsule, Segment, segment_distance};
use nalgebra::Point3;

fn seg(a: [f64; 3], b: [f64; 3]) -> Segment {
    Segment::new(Point3::from(a), Point3::from(b))
}

#[test]
fn segment_distances_by_hand() {
    // Crossing perpendicular segments one apart in z.
    assert!(
        (segment_distance(&seg([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]), &seg([0.0, -1.0, 1.0], [0.0, 1.0, 1.0]))
            - 1.0)
            .abs()
            < 1e-15
    );
    // Parallel, overlapping, 0.5 apart.
    assert!(
        (segment_distance(&seg([0.0, 0.0, 0.0], [2.0, 0.0, 0.0]), &seg([1.0, 0.5, 0.0], [3.0, 0.5, 0.0]))
            - 0.5)
            .abs()
            < 1e-15
    );
    // Parallel, disjoint along their line: end to end, 3-4-5 triangle.
    assert!(
        (segment_distance(&seg([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]), &seg([4.0, 4.0, 0.0], [5.0, 4.0, 0.0]))
            - 5.0)
            .abs()
            < 1e-12
    );
    // Collinear, gap of 2.
    assert!(
        (segment_distance(&seg([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]), &seg([3.0, 0.0, 0.0], [4.0, 0.0, 0.0]))
            - 2.0)
            .abs()
            < 1e-15
    );
    // Endpoint of one to the interior of the other.
    assert!(
        (segment_distance(&seg([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]), &seg([-1.0, 2.0, 3.0], [1.0, 2.0, 3.0]))
            - 8f64.sqrt())
        .abs()
            < 1e-12
    );
    // Degenerate: points.
    assert!(
        (segment_distance(&seg([1.0, 1.0, 1.0], [1.0, 1.0, 1.0]), &seg([1.0, 1.0, 3.0], [1.0, 1.0, 3.0]))
            - 2.0)
            .abs()
            < 1e-15
    );
    assert!(
        (segment_distance(&seg([0.0, 3.0, 0.0], [0.0, 3.0, 0.0]), &seg([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]))
            - 3.0)
            .abs()
            < 1e-15
    );
    // Intersecting.
    assert!(
        segment_distance(&seg([-1.0, -1.0, 0.0], [1.0, 1.0, 0.0]), &seg([-1.0, 1.0, 0.0], [1.0, -1.0, 0.0]))
            < 1e-15
    );
    // Symmetric.
    let (p, q) = (seg([0.1, 0.2, 0.3], [1.0, -0.5, 0.2]), seg([0.4, 0.4, -1.0], [0.2, 0.0, 1.0]));
    assert!((segment_distance(&p, &q) - segment_distance(&q, &p)).abs() < 1e-15);
}

#[test]
fn segment_distance_is_the_minimum_over_sampled_points() {
    let mut state = 12345u64;
    let mut r = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..200 {
        let p = seg([r(), r(), r()], [r(), r(), r()]);
        let q = seg([r(), r(), r()], [r(), r(), r()]);
        let d = segment_distance(&p, &q);
        let mut brute = f64::INFINITY;
        for i in 0..=200 {
            for j in 0..=200 {
                brute = brute.min((p.at(f64::from(i) / 200.0) - q.at(f64::from(j) / 200.0)).norm());
            }
        }
        assert!(d <= brute + 1e-12 && brute - d < 0.02, "{d} vs {brute}");
    }
}

#[test]
fn capsules_touching_at_the_sum_of_radii() {
    let a = Capsule { segment: seg([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]), radius: 0.02 };
    let near = Capsule { segment: seg([0.5, 0.024, -1.0], [0.5, 0.024, 1.0]), radius: 0.005 };
    let far = Capsule { segment: seg([0.5, 0.026, -1.0], [0.5, 0.026, 1.0]), radius: 0.005 };
    assert!(a.overlaps(&near));
    assert!(!a.overlaps(&far));
}
