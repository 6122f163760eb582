//! The controller over run-time dimensions (`Dyn`): a 50-joint planar arm learned with the
//! options for redundant arms, the same bits as fixed dimensions for the same config and seed,
//! and the checks of the new options and of the dimensions.

use local_linear_map::{
    ControllerParams, CorrectionGain, Learner, LevelInit, LevelParams, NeighbourTargets, NetworkParams,
    Plant, Precision,
};
use nalgebra::{DVector, Dyn, OVector, U2, Vector2};
use nested_som::Schedule;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt, SeedableRng};

use crate::{ARM, Arm, params};

/// An N-link planar arm of total length 1, base at the origin, joint 0 measured from +y and
/// each further joint relative to the link before; joints clamped to +-pi/2 (the learner is
/// not told). The signal is the hand's position.
struct Chain {
    links: usize,
}

impl Chain {
    fn hand(&self, phi: &DVector<f64>) -> Vector2<f64> {
        let length = 1.0 / self.links as f64;
        let (mut angle, mut hand) = (0.0, Vector2::zeros());
        for &p in phi.iter() {
            angle += p.clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
            hand += length * Vector2::new(-angle.sin(), angle.cos());
        }
        hand
    }

    fn target<R: Rng + ?Sized>(rng: &mut R) -> Vector2<f64> {
        Vector2::new(rng.random_range(-0.3..0.3), rng.random_range(0.74..0.92))
    }

    /// A symmetric arc with the hand at (0, 0.83): equal relative angles `a`, the first link
    /// at `-(N - 1) a / 2`.
    fn arc(&self) -> Vec<f64> {
        let n = self.links;
        let posture = |a: f64| {
            let mut phi = vec![a; n];
            phi[0] = -(n as f64 - 1.0) * a / 2.0;
            phi
        };
        let (mut low, mut high) = (0.0, std::f64::consts::PI / n as f64);
        for _ in 0..60 {
            let mid = 0.5 * (low + high);
            let y = self.hand(&DVector::from_vec(posture(mid))).y;
            if y > 0.83 { low = mid } else { high = mid }
        }
        posture(0.5 * (low + high))
    }
}

impl Plant<Dyn, Dyn> for Chain {
    type Target = Vector2<f64>;
    type Error = std::convert::Infallible;

    fn target_signal<R: Rng + ?Sized>(
        &self,
        t: &Vector2<f64>,
        _: &mut R,
    ) -> Result<DVector<f64>, Self::Error> {
        Ok(DVector::from_column_slice(t.as_slice()))
    }

    fn effector_signal<R: Rng + ?Sized>(
        &self,
        phi: &DVector<f64>,
        _: &mut R,
    ) -> Result<DVector<f64>, Self::Error> {
        Ok(DVector::from_column_slice(self.hand(phi).as_slice()))
    }
}

/// The params of the redundant arm: one 12 x 4 level over the hand's position, damping and
/// exploration on.
fn chain_params(chain: &Chain, steps: usize) -> ControllerParams {
    let exp = Schedule::exponential;
    ControllerParams {
        network: NetworkParams {
            levels: vec![LevelParams {
                shape: vec![12, 4],
                input: 0..2,
                rate: exp(1.0, 0.01),
                width: exp(3.0, 0.3),
                output_width: exp(3.0, 0.5),
                init: LevelInit::Samples,
            }],
            cutoff: 0.0,
            shared_slice: nested_som::SharedSlice::Coarsest,
        },
        output_rate: exp(0.8, 0.3),
        delta1: 1.0,
        min_dv_norm2: 1e-4,
        initial_posture: chain.arc(),
        posture_noise: 0.1,
        matrix_std: 0.1,
        steps,
        neighbour_targets: NeighbourTargets::Plain,
        precision: Precision::F64,
        dv_damping: 1e-4,
        exploration: 0.03,
        hindsight: 0.0,
    }
}

/// Mean hand distance to 200 held-out targets after `corrections` corrections of `gain`, and
/// the mean number of moves a trial made.
fn chain_error(
    learner: &Learner<Dyn, Dyn>,
    chain: &Chain,
    corrections: usize,
    gain: CorrectionGain,
) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let (mut error, mut moves) = (0.0, 0.0);
    for _ in 0..200 {
        let t = Chain::target(&mut rng);
        let u = DVector::from_column_slice(t.as_slice());
        let trial = learner.trial_visiting(chain, &u, corrections, gain, &mut rng, |_, _| {}).unwrap();
        error += (chain.hand(&trial.last) - t).norm();
        moves += trial.moves() as f64;
    }
    (error / 200.0, moves / 200.0)
}

#[test]
fn a_fifty_joint_arm_of_run_time_dimensions_learns_to_place_its_hand() {
    let chain = Chain { links: 50 };
    let steps = 5000;
    let config = chain_params(&chain, steps).check_dyn().unwrap();
    assert_eq!((config.inputs(), config.joints()), (Dyn(2), Dyn(50)));
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut learner = Learner::new(&config, &chain, Chain::target, &mut rng).unwrap();
    let (untrained, _) = chain_error(&learner, &chain, 1, CorrectionGain::Unit);
    while learner.step() < steps {
        let t = Chain::target(&mut rng);
        learner.train_step(&chain, &t, &mut rng).unwrap();
    }
    let (one, moves_one) = chain_error(&learner, &chain, 1, CorrectionGain::Unit);
    let (backtracked, moves) = chain_error(&learner, &chain, 10, CorrectionGain::Backtrack);
    println!(
        "untrained {untrained:.4}, 1 correction {one:.5}, 10 backtracked {backtracked:.5} in {moves:.2} moves"
    );
    assert!(untrained > 0.05, "{untrained}");
    // Measured 0.05 % of the reach (1) after one correction, 0.001 % after ten backtracked
    // ones (about 12 moves); 32 % untrained.
    assert!(one < 0.005, "{one}");
    assert_eq!(moves_one, 2.0);
    // Step control never ends farther than the first kept correction allows, and counts its moves.
    assert!(backtracked <= one, "{backtracked} vs {one}");
    assert!((2.0..=1.0 + 10.0 * 5.0 + 1.0).contains(&moves), "{moves}");
    // Saved and restored exactly.
    let back = Learner::from_state(&config, learner.state()).unwrap();
    assert_eq!(back.state(), learner.state());
}

/// The two-link arm of `main.rs` seen through run-time dimensions.
struct DynArm;

impl Plant<Dyn, Dyn> for DynArm {
    type Target = nalgebra::Point2<f64>;
    type Error = &'static str;

    fn target_signal<R: Rng + ?Sized>(
        &self,
        t: &Self::Target,
        rng: &mut R,
    ) -> Result<DVector<f64>, Self::Error> {
        Ok(DVector::from_column_slice(ARM.target_signal(t, rng)?.as_slice()))
    }

    fn effector_signal<R: Rng + ?Sized>(
        &self,
        phi: &DVector<f64>,
        rng: &mut R,
    ) -> Result<DVector<f64>, Self::Error> {
        let phi = OVector::<f64, U2>::from_column_slice(phi.as_slice());
        Ok(DVector::from_column_slice(ARM.effector_signal(&phi, rng)?.as_slice()))
    }
}

/// States and trial postures after `steps` steps of `p`, with fixed and with run-time
/// dimensions (approach steps every third step).
fn both(p: &ControllerParams, steps: usize) -> [(local_linear_map::LearnerState, Vec<f64>); 2] {
    let fixed = {
        let config = p.clone().check::<U2, U2>().unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut l = Learner::new(&config, &ARM, Arm::target, &mut rng).unwrap();
        while l.step() < steps {
            let t = Arm::target(&mut rng);
            if l.step() % 3 == 2 {
                l.train_step_approach(&ARM, &ARM, 0.7, &t, &mut rng)
            } else {
                l.train_step(&ARM, &t, &mut rng)
            }
            .unwrap();
        }
        let t = Arm::target(&mut rng);
        let trial =
            l.trial_visiting(&ARM, &t.coords, 6, CorrectionGain::Backtrack, &mut rng, |_, _| {}).unwrap();
        (l.state(), trial.last.iter().copied().chain([trial.moves() as f64]).collect())
    };
    let dynamic = {
        let config = p.clone().check_dyn().unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut l = Learner::new(&config, &DynArm, Arm::target, &mut rng).unwrap();
        while l.step() < steps {
            let t = Arm::target(&mut rng);
            if l.step() % 3 == 2 {
                l.train_step_approach(&DynArm, &DynArm, 0.7, &t, &mut rng)
            } else {
                l.train_step(&DynArm, &t, &mut rng)
            }
            .unwrap();
        }
        let t = DVector::from_column_slice(Arm::target(&mut rng).coords.as_slice());
        let trial = l.trial_visiting(&DynArm, &t, 6, CorrectionGain::Backtrack, &mut rng, |_, _| {}).unwrap();
        (l.state(), trial.last.iter().copied().chain([trial.moves() as f64]).collect())
    };
    [fixed, dynamic]
}

#[test]
fn fixed_and_run_time_dimensions_give_the_same_bits() {
    let mut variants = vec![params(600)];
    let mut p = params(600);
    p.neighbour_targets = NeighbourTargets::Shifted;
    variants.push(p);
    let mut p = params(600);
    p.precision = Precision::F32;
    variants.push(p);
    let mut p = params(600);
    (p.dv_damping, p.exploration) = (1e-3, 0.02);
    variants.push(p);
    for p in &variants {
        let [fixed, dynamic] = both(p, 600);
        // Every operation is the same in the same order, so equality is exact (bits of NaN aside,
        // and there are none).
        assert_eq!(fixed, dynamic, "{p:?}");
    }
}

#[test]
fn damping_and_exploration_change_the_learning_and_zero_is_the_book() {
    let base = both(&params(300), 300)[0].clone();
    let mut damped = params(300);
    damped.dv_damping = 1e-3;
    assert_ne!(both(&damped, 300)[0], base);
    let mut explored = params(300);
    explored.exploration = 0.01;
    assert_ne!(both(&explored, 300)[0], base);
    // Explicit zeros are the defaults (and the recorded bits of `golden.rs`).
    let mut zeros = params(300);
    (zeros.dv_damping, zeros.exploration) = (0.0, 0.0);
    assert_eq!(both(&zeros, 300)[0], base);
}

#[test]
fn the_new_options_and_the_dimensions_are_checked() {
    let fails = |edit: &dyn Fn(&mut ControllerParams), path: &str| {
        let mut p = params(100);
        edit(&mut p);
        assert_eq!(p.clone().check::<U2, U2>().expect_err(path).path, path);
        assert_eq!(p.check_dyn().expect_err(path).path, path);
    };
    fails(&|p| p.dv_damping = -1e-3, "dv_damping");
    fails(&|p| p.dv_damping = f64::NAN, "dv_damping");
    fails(&|p| p.dv_damping = f64::INFINITY, "dv_damping");
    fails(&|p| p.dv_damping = 1e3, "dv_damping");
    fails(&|p| p.exploration = -0.1, "exploration");
    fails(&|p| p.exploration = f64::NAN, "exploration");
    fails(&|p| p.exploration = 11.0, "exploration");
    fails(&|p| p.initial_posture.clear(), "initial_posture");
    let mut ok = params(100);
    (ok.dv_damping, ok.exploration) = (local_linear_map::MAX_DV_DAMPING, local_linear_map::MAX_EXPLORATION);
    assert!(ok.check_dyn().is_ok());
    // Fixed dimensions are checked against the params, run-time ones taken from them.
    let mut three = params(100);
    three.initial_posture = vec![0.1, 0.2, 0.3];
    assert_eq!(three.clone().check::<U2, U2>().unwrap_err().path, "initial_posture");
    assert_eq!(three.clone().check_dyn().unwrap().joints(), Dyn(3));
    assert_eq!(three.clone().check_dims(Dyn(5), Dyn(3)).unwrap().inputs(), Dyn(5));
    assert_eq!(three.clone().check_dims(U2, Dyn(4)).unwrap_err().path, "initial_posture");
    assert_eq!(three.check_dims(Dyn(1), Dyn(3)).unwrap_err().path, "network.levels[0].input");
}
