//! Capsule distances against hand-computed cases, and path checks.

use grasp::collision::{
    ArmPart, Capsule, cylinder_capsule, max_displacement, path_collision, posture_collision, segment_distance,
};
use grasp::{Cylinder, World};
use kinematics::{Joints, Segment};
use nalgebra::{Point3, Vector3};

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

/// An exact grasp: closed-form IK puts the gripper centre on the centre, the normal along the
/// axis. The jaws straddle the cylinder with 0.035 - 0.02 - 0.005 = 0.01 to spare.
#[test]
fn an_exact_grasp_does_not_collide_and_a_shifted_one_does() {
    let world = World::default();
    let c = Cylinder { centre: Point3::new(0.5, 0.1, 0.1), axis: Vector3::new(0.0, 0.0, 1.0) };
    let obstacle = cylinder_capsule(&c, 0.1, 0.02);
    let phi = world.arm().inverse(&c.centre, &c.axis).unwrap();
    assert_eq!(posture_collision(world.arm(), &phi, &obstacle), None);
    // Shift the cylinder 0.012 along b: a jaw hits (clearance 0.01).
    let pose = world.arm().forward(&phi);
    let shifted = Cylinder { centre: c.centre + 0.012 * pose.binormal, ..c };
    let obstacle = cylinder_capsule(&shifted, 0.1, 0.02);
    assert_eq!(posture_collision(world.arm(), &phi, &obstacle), Some(ArmPart::Jaw));
    // Rotate the cylinder into the jaws' plane: it lies across them, the jaws hit too.
    let across = Cylinder { axis: pose.binormal, ..c };
    assert!(posture_collision(world.arm(), &phi, &cylinder_capsule(&across, 0.1, 0.02)).is_some());
}

#[test]
fn a_path_through_the_cylinder_is_caught() {
    let world = World::default();
    let arm = world.arm();
    // Sweep the base angle across a cylinder standing beside the gripper: both ends clear, the
    // middle of the path passes through it.
    let from = Joints::new(-0.4, 0.3, -1.6, 0.5, 0.0);
    let to = Joints::new(0.4, 0.3, -1.6, 0.5, 0.0);
    let mid = arm.forward(&Joints::new(0.0, 0.3, -1.6, 0.5, 0.0));
    let c = Cylinder { centre: mid.centre, axis: Vector3::z() };
    let obstacle = cylinder_capsule(&c, 0.1, 0.02);
    assert_eq!(posture_collision(arm, &from, &obstacle), None);
    assert_eq!(posture_collision(arm, &to, &obstacle), None);
    let hit =
        path_collision(arm, &from, &to, &obstacle, 0.0025).expect("the sweep passes through the cylinder");
    assert!(hit.at > 0.3 && hit.at < 0.7, "{hit:?}");
    // Checking only the ends (a resolution coarser than the whole sweep) misses it.
    assert!(max_displacement(arm, &(to - from)) > 0.5);
    assert_eq!(path_collision(arm, &from, &to, &obstacle, 10.0), None);
}
