//! A user of the controller crate outside the Visuomotor workspace: a three-link planar arm
//! places its hand at a point with a given orientation. It defines its own plant and its own
//! target type, and learns with a two-level map (a lattice over the hand position, each node
//! holding a lattice over the hand orientation) carrying local linear maps: the structure of
//! chapter 12 of Ritter, Martinetz and Schulten, on a plant that has no cameras.
//!
//! Run with `cargo run --release --manifest-path standalone/reacher/Cargo.toml`. Exits with an
//! error if the learned controller misses the accuracy it is known to reach.

use local_linear_map::nalgebra::{Point2, SVector, U3, U4, Vector4};
use local_linear_map::rand::rngs::ChaCha8Rng;
use local_linear_map::rand::{Rng, RngExt, SeedableRng};
use local_linear_map::{ControllerParams, Learner, LevelInit, LevelParams, NetworkParams, Plant};
use nested_som::Schedule;

/// Where the hand should be, and which way it should point.
#[derive(Clone, Copy, Debug)]
struct Pose {
    point: Point2<f64>,
    /// Hand angle in radians, from the x axis.
    angle: f64,
}

/// A three-link planar arm on a fixed base; its sensor reports the hand's position and the
/// direction it points, as `(x, y, cos a, sin a)`.
struct ThreeLink {
    links: [f64; 3],
}

impl ThreeLink {
    fn hand(&self, phi: &SVector<f64, 3>) -> Pose {
        let mut p = Point2::origin();
        let mut a = 0.0;
        for (len, t) in self.links.iter().zip(phi.iter()) {
            a += t;
            p += *len * local_linear_map::nalgebra::Vector2::new(a.cos(), a.sin());
        }
        Pose { point: p, angle: a }
    }

    /// A reachable pose: the hand at random joint angles of the working range.
    fn random_pose<R: Rng + ?Sized>(&self, rng: &mut R) -> Pose {
        let phi = SVector::<f64, 3>::new(
            rng.random_range(0.2..1.2),
            rng.random_range(0.3..1.5),
            rng.random_range(0.3..1.5),
        );
        self.hand(&phi)
    }
}

fn signal(p: &Pose) -> Vector4<f64> {
    Vector4::new(p.point.x, p.point.y, p.angle.cos(), p.angle.sin())
}

impl Plant<U4, U3> for ThreeLink {
    type Target = Pose;
    type Error = std::convert::Infallible;

    fn target_signal<R: Rng + ?Sized>(&self, t: &Pose, _: &mut R) -> Result<Vector4<f64>, Self::Error> {
        Ok(signal(t))
    }

    fn effector_signal<R: Rng + ?Sized>(
        &self,
        phi: &SVector<f64, 3>,
        _: &mut R,
    ) -> Result<Vector4<f64>, Self::Error> {
        Ok(signal(&self.hand(phi)))
    }
}

/// Mean position error (% of the reach) and angle error (degrees) over `tests` after the gross
/// move and `corrections` corrective moves.
fn errors(learner: &Learner<U4, U3>, arm: &ThreeLink, tests: &[Pose], corrections: usize) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let reach: f64 = arm.links.iter().sum();
    let (mut pos, mut ang) = (0.0, 0.0);
    for t in tests {
        // A trial fails only on a signal that is not finite, which this plant never gives.
        let trial = learner.trial(arm, t, corrections, &mut rng).expect("finite signals");
        let hand = arm.hand(&trial.last);
        pos += (hand.point - t.point).norm() / reach;
        let d = hand.angle - t.angle;
        ang += d.sin().atan2(d.cos()).abs();
    }
    let n = tests.len() as f64;
    (100.0 * pos / n, (ang / n).to_degrees())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = ThreeLink { links: [0.4, 0.3, 0.2] };
    let steps = 8000;
    let exp = Schedule::exponential;
    let params = ControllerParams {
        network: NetworkParams {
            levels: vec![
                LevelParams {
                    shape: vec![6, 6],
                    input: 0..2,
                    rate: exp(1.0, 0.01),
                    width: exp(3.0, 0.3),
                    output_width: exp(2.0, 0.4),
                    init: LevelInit::Samples,
                },
                LevelParams {
                    shape: vec![5],
                    input: 2..4,
                    rate: exp(1.0, 0.01),
                    width: exp(2.0, 0.2),
                    output_width: exp(1.5, 0.4),
                    init: LevelInit::Samples,
                },
            ],
            cutoff: 0.0,
            shared_slice: nested_som::SharedSlice::Coarsest,
        },
        output_rate: exp(0.8, 0.3),
        delta1: 1.0,
        min_dv_norm2: 1e-14,
        initial_posture: vec![0.7, 0.9, 0.9],
        posture_noise: 0.1,
        matrix_std: 0.1,
        steps,
        neighbour_targets: local_linear_map::NeighbourTargets::Plain,
        precision: local_linear_map::Precision::F64,
        dv_damping: 0.0,
        exploration: 0.0,
        hindsight: 0.0,
    };
    let config = params.check::<U4, U3>()?;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let Ok(mut learner) = Learner::new(&config, &arm, |rng| arm.random_pose(rng), &mut rng);
    let mut test_rng = ChaCha8Rng::seed_from_u64(12);
    let tests: Vec<Pose> = (0..500).map(|_| arm.random_pose(&mut test_rng)).collect();
    println!(
        "three-link planar arm, 6x6 map of 5-unit lattices ({} leaves), {steps} steps",
        learner.som().leaf_count()
    );
    println!("{:>6} {:>22} {:>22}", "step", "1 correction", "3 corrections");
    let show = |learner: &Learner<U4, U3>| {
        let (p1, a1) = errors(learner, &arm, &tests, 1);
        let (p3, a3) = errors(learner, &arm, &tests, 3);
        println!("{:>6} {p1:>9.3} % {a1:>7.3} deg {p3:>9.3} % {a3:>7.3} deg", learner.step());
        (p1, a1, p3, a3)
    };
    let mut last = show(&learner);
    while learner.step() < steps {
        let target = arm.random_pose(&mut rng);
        learner.train_step(&arm, &target, &mut rng)?;
        if learner.step() % 2000 == 0 {
            last = show(&learner);
        }
    }
    let (p1, a1, p3, a3) = last;
    // Measured: 0.14 % and 0.02 degrees after one correction, seven times less after three.
    if !(p1 < 1.0 && a1 < 2.0 && p3 < p1 && a3 < a1) {
        return Err(format!("the controller did not learn: {p1:.3} %, {a1:.3} deg").into());
    }
    Ok(())
}
