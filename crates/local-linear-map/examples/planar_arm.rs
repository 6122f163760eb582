//! The controller learning a planar two-link arm's inverse kinematics from its own moves, with
//! no cameras and no model: the arm's "sensor" reports where its hand is, and the learner finds
//! which joint angles put the hand on a target.
//!
//! Run with `cargo run --release -p local-linear-map --example planar_arm`.

use local_linear_map::{ControllerParams, Learner, LevelInit, LevelParams, NetworkParams, Plant, TrialError};
use nalgebra::{Point2, SVector, U2, Vector2};
use nested_som::Schedule;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt, SeedableRng};

/// A planar arm of two links, shoulder at the origin, reaching points in the plane.
struct PlanarArm {
    upper: f64,
    fore: f64,
}

impl PlanarArm {
    fn hand(&self, phi: &SVector<f64, 2>) -> Point2<f64> {
        let (a, b) = (phi[0], phi[0] + phi[1]);
        Point2::new(self.upper * a.cos() + self.fore * b.cos(), self.upper * a.sin() + self.fore * b.sin())
    }

    /// A reachable target: the hand at random joint angles of the working range.
    fn random_target<R: Rng + ?Sized>(&self, rng: &mut R) -> Point2<f64> {
        let phi = SVector::<f64, 2>::new(rng.random_range(0.0..1.5), rng.random_range(0.4..2.4));
        self.hand(&phi)
    }
}

impl Plant<U2, U2> for PlanarArm {
    type Target = Point2<f64>;
    type Error = std::convert::Infallible;

    fn target_signal<R: Rng + ?Sized>(
        &self,
        t: &Point2<f64>,
        _: &mut R,
    ) -> Result<Vector2<f64>, Self::Error> {
        Ok(t.coords)
    }

    fn effector_signal<R: Rng + ?Sized>(
        &self,
        phi: &SVector<f64, 2>,
        _: &mut R,
    ) -> Result<Vector2<f64>, Self::Error> {
        Ok(self.hand(phi).coords)
    }
}

/// Mean distance from hand to target over `targets`, after the gross move and `corrections`
/// corrective moves.
fn mean_error(
    learner: &Learner<U2, U2>,
    arm: &PlanarArm,
    targets: &[Point2<f64>],
    corrections: usize,
    rng: &mut ChaCha8Rng,
) -> Result<f64, TrialError<std::convert::Infallible>> {
    let mut sum = 0.0;
    for t in targets {
        let trial = learner.trial(arm, t, corrections, rng)?;
        sum += (arm.hand(&trial.last) - t).norm();
    }
    Ok(sum / targets.len() as f64)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = PlanarArm { upper: 0.5, fore: 0.4 };
    let steps = 5000;
    let params = ControllerParams {
        network: NetworkParams {
            levels: vec![LevelParams {
                shape: vec![8, 8],
                input: 0..2,
                rate: Schedule::exponential(1.0, 0.01),
                width: Schedule::exponential(3.0, 0.3),
                output_width: Schedule::exponential(2.0, 0.5),
                init: LevelInit::Samples,
            }],
            cutoff: 0.0,
            shared_slice: nested_som::SharedSlice::Coarsest,
        },
        output_rate: Schedule::exponential(0.8, 0.3),
        delta1: 1.0,
        min_dv_norm2: 1e-14,
        initial_posture: vec![0.7, 1.4],
        posture_noise: 0.1,
        matrix_std: 0.1,
        steps,
        neighbour_targets: local_linear_map::NeighbourTargets::Plain,
        precision: local_linear_map::Precision::F64,
        dv_damping: 0.0,
        exploration: 0.0,
        hindsight: 0.0,
    };
    let config = params.check::<U2, U2>()?;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut learner =
        Learner::new(&config, &arm, |rng| arm.random_target(rng), &mut rng).map_err(|e| format!("{e:?}"))?;
    let mut test_rng = ChaCha8Rng::seed_from_u64(2);
    let tests: Vec<Point2<f64>> = (0..500).map(|_| arm.random_target(&mut test_rng)).collect();
    let reach = arm.upper + arm.fore;
    println!(
        "planar two-link arm, 8x8 map, {steps} steps; mean hand-to-target distance, % of the reach {reach}:"
    );
    println!("{:>6} {:>12} {:>12} {:>12}", "step", "gross move", "1 correction", "3 corrections");
    let report =
        |learner: &Learner<U2, U2>, rng: &mut ChaCha8Rng| -> Result<(), Box<dyn std::error::Error>> {
            let mut e = |k| mean_error(learner, &arm, &tests, k, rng).map(|e| 100.0 * e / reach);
            println!("{:>6} {:>12.3} {:>12.3} {:>12.3}", learner.step(), e(0)?, e(1)?, e(3)?);
            Ok(())
        };
    report(&learner, &mut rng)?;
    while learner.step() < steps {
        let target = arm.random_target(&mut rng);
        learner.train_step(&arm, &target, &mut rng)?;
        if learner.step() % 1000 == 0 {
            report(&learner, &mut rng)?;
        }
    }
    Ok(())
}
