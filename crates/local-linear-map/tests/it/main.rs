//! The controller on a plant of its own: a planar two-link arm learned from its own moves with
//! an asserted error bound, the one config check naming its fields, saved states that must fit,
//! and plants that cannot sense or give non-finite signals.

use local_linear_map::{
    ControllerParams, InitError, Learner, LearnerState, LevelInit, LevelParams, NetworkParams, Plant,
    TrialError,
};
use nalgebra::{Point2, SVector, U2, Vector2};
use nested_som::Schedule;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt, SeedableRng};

mod dims;
mod golden;

/// A planar two-link arm, shoulder at the origin; `blind` makes every target unseen and
/// `broken` every effector signal NaN.
pub(crate) struct Arm {
    blind: bool,
    broken: bool,
}

impl Arm {
    fn hand(phi: &SVector<f64, 2>) -> Point2<f64> {
        let (a, b) = (phi[0], phi[0] + phi[1]);
        Point2::new(0.5 * a.cos() + 0.4 * b.cos(), 0.5 * a.sin() + 0.4 * b.sin())
    }

    pub(crate) fn target<R: Rng + ?Sized>(rng: &mut R) -> Point2<f64> {
        Self::hand(&SVector::<f64, 2>::new(rng.random_range(0.0..1.5), rng.random_range(0.4..2.4)))
    }
}

impl Plant<U2, U2> for Arm {
    type Target = Point2<f64>;
    type Error = &'static str;

    fn target_signal<R: Rng + ?Sized>(
        &self,
        t: &Point2<f64>,
        _: &mut R,
    ) -> Result<Vector2<f64>, &'static str> {
        if self.blind { Err("blind") } else { Ok(t.coords) }
    }

    fn effector_signal<R: Rng + ?Sized>(
        &self,
        phi: &SVector<f64, 2>,
        _: &mut R,
    ) -> Result<Vector2<f64>, &'static str> {
        if self.broken { Ok(Vector2::repeat(f64::NAN)) } else { Ok(Self::hand(phi).coords) }
    }
}

pub(crate) const ARM: Arm = Arm { blind: false, broken: false };

pub(crate) fn params(steps: usize) -> ControllerParams {
    let exp = Schedule::exponential;
    ControllerParams {
        network: NetworkParams {
            levels: vec![LevelParams {
                shape: vec![8, 8],
                input: 0..2,
                rate: exp(1.0, 0.01),
                width: exp(3.0, 0.3),
                output_width: exp(2.0, 0.5),
                init: LevelInit::Samples,
            }],
            cutoff: 0.0,
            shared_slice: nested_som::SharedSlice::Coarsest,
        },
        output_rate: exp(0.8, 0.3),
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
    }
}

fn trained(steps: usize, seed: u64) -> Learner<U2, U2> {
    let config = params(steps).check::<U2, U2>().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut learner = Learner::new(&config, &ARM, Arm::target, &mut rng).unwrap();
    while learner.step() < steps {
        let t = Arm::target(&mut rng);
        learner.train_step(&ARM, &t, &mut rng).unwrap();
    }
    learner
}

fn mean_error(learner: &Learner<U2, U2>, corrections: usize) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let tests: Vec<_> = (0..300).map(|_| Arm::target(&mut rng)).collect();
    let sum: f64 = tests
        .iter()
        .map(|t| (Arm::hand(&learner.trial(&ARM, t, corrections, &mut rng).unwrap().last) - t).norm())
        .sum();
    sum / tests.len() as f64
}

#[test]
fn a_planar_arm_learns_its_inverse_kinematics_from_its_own_moves() {
    let untrained = trained(1, 1);
    let learner = trained(3000, 1);
    // Measured: about 40 % of the reach (0.9) untrained; after 3000 steps 0.3 % after one
    // correction and 0.02 % after three.
    assert!(mean_error(&untrained, 1) > 0.2, "{}", mean_error(&untrained, 1));
    assert!(mean_error(&learner, 1) < 0.01 * 0.9, "{}", mean_error(&learner, 1));
    assert!(mean_error(&learner, 3) < 0.2 * mean_error(&learner, 1));
    assert!(mean_error(&learner, 1) < mean_error(&learner, 0));
    // Deterministic for a seed.
    assert_eq!(learner.state(), trained(3000, 1).state());
    assert_ne!(learner.state(), trained(3000, 2).state());
}

#[test]
fn the_check_names_the_field() {
    let fails = |edit: &dyn Fn(&mut ControllerParams), path: &str| {
        let mut p = params(100);
        edit(&mut p);
        let e = p.check::<U2, U2>().expect_err(path);
        assert_eq!(e.path, path, "{e}");
    };
    fails(&|p| p.steps = 0, "steps");
    fails(&|p| p.network.levels[0].shape = vec![8, 0], "network.levels[0].shape[1]");
    fails(&|p| p.network.levels[0].input = 0..3, "network.levels[0].input");
    fails(&|p| p.network.levels.clear(), "network.levels");
    fails(
        &|p| p.network.levels[0].init = LevelInit::Uniform { low: 1.0, high: 0.0 },
        "network.levels[0].init",
    );
    fails(&|p| p.network.cutoff = 1.0, "network.cutoff");
    fails(&|p| p.output_rate = Schedule::Constant(f64::NAN), "output_rate");
    fails(&|p| p.delta1 = 0.0, "delta1");
    fails(&|p| p.min_dv_norm2 = -1.0, "min_dv_norm2");
    fails(&|p| p.initial_posture = vec![0.0; 3], "initial_posture");
    fails(&|p| p.initial_posture = vec![0.0, f64::INFINITY], "initial_posture[1]");
    fails(&|p| p.posture_noise = f64::NAN, "posture_noise");
    fails(&|p| p.matrix_std = 0.0, "matrix_std");
    assert!(params(100).check::<U2, U2>().is_ok());
}

#[test]
fn a_saved_state_restores_exactly_and_must_fit() {
    let learner = trained(500, 3);
    let config = params(500).check::<U2, U2>().unwrap();
    let back = Learner::from_state(&config, learner.state()).unwrap();
    assert_eq!(back.state(), learner.state());
    assert_eq!(back.step(), 500);
    let mut short = learner.state();
    short.phi.pop();
    assert!(Learner::from_state(&config, short).is_err());
    let mut bad = learner.state();
    bad.matrices[0] = f64::NAN;
    assert!(Learner::from_state(&config, bad).is_err());
    let mut other = params(500);
    other.network.levels[0].shape = vec![4, 4];
    let e = Learner::from_state(&other.check::<U2, U2>().unwrap(), learner.state()).unwrap_err();
    assert_eq!(e.path, "som");
    // A learner may go on past its schedules' t_max: they stay at their final values.
    let past = Learner::from_state(&params(100).check::<U2, U2>().unwrap(), learner.state()).unwrap();
    assert_eq!(past.progress(), 5.0);
    let mut restarted = learner.state();
    restarted.restart =
        Some(local_linear_map::ScheduleRestart { at: 400, from: 1.5, over: 100, outputs_only: false });
    let e = Learner::from_state(&config, restarted).unwrap_err();
    assert_eq!(e.path, "restart");
}

#[test]
fn a_schedule_restart_raises_the_progress_back_and_lets_it_end_again() {
    let mut learner = trained(500, 3);
    assert_eq!(learner.progress(), 1.0);
    learner.restart_schedules(0.2, 100, false);
    assert!((learner.progress() - 0.2).abs() < 1e-12);
    let plant = Arm { blind: false, broken: false };
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..50 {
        let t = Arm::target(&mut rng);
        learner.train_step(&plant, &t, &mut rng).unwrap();
    }
    assert!((learner.progress() - 0.6).abs() < 1e-12, "{}", learner.progress());
    let saved = learner.state();
    assert_eq!(saved.restart.map(|r| (r.at, r.over)), Some((500, 100)));
    for _ in 0..60 {
        let t = Arm::target(&mut rng);
        learner.train_step(&plant, &t, &mut rng).unwrap();
    }
    assert!(learner.restart().unwrap().done(learner.step()));
    // The residual is what the learner saw after its last corrective move.
    assert!(learner.last_residual().iter().all(|v| v.is_finite()));
    // Restored, it goes on as it was.
    let config = params(500).check::<U2, U2>().unwrap();
    let back = Learner::from_state(&config, saved).unwrap();
    assert!((back.progress() - 0.6).abs() < 1e-12);
}

#[test]
fn a_plant_that_never_senses_its_targets_is_an_error_not_a_panic() {
    let config = params(100).check::<U2, U2>().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let blind = Arm { blind: true, broken: false };
    let e = Learner::new(&config, &blind, Arm::target, &mut rng).unwrap_err();
    assert_eq!(e, InitError::NoSensedTarget { level: 0, last: "blind" });
    assert!(e.to_string().contains("1000"), "{e}");
}

#[test]
fn non_finite_signals_teach_nothing() {
    let mut learner = trained(200, 5);
    let before = learner.state();
    let broken = Arm { blind: false, broken: true };
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let t = Arm::target(&mut rng);
    assert_eq!(learner.train_step(&broken, &t, &mut rng), Err(TrialError::NotFinite));
    assert_eq!(
        learner.train_step(&Arm { blind: true, broken: false }, &t, &mut rng),
        Err(TrialError::TargetUnseen("blind"))
    );
    assert!(learner.trial(&broken, &t, 1, &mut rng).is_err());
    // The broken plant's gross move was made (and counted); nothing else changed.
    let after = learner.state();
    assert_eq!(after.moves, before.moves.map(|m| m + 1));
    assert_eq!(LearnerState { moves: before.moves, ..after }, before);
}

#[test]
fn f32_storage_learns_as_well_and_its_state_resumes_exactly() {
    let mut p = params(3000);
    p.precision = local_linear_map::Precision::F32;
    let config = p.check::<U2, U2>().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut learner = Learner::new(&config, &ARM, Arm::target, &mut rng).unwrap();
    assert_eq!(learner.maps().precision(), local_linear_map::Precision::F32);
    // Targets drawn per step from a generator of their own, so that a copy can replay them.
    let target = |step: usize| Arm::target(&mut ChaCha8Rng::seed_from_u64(1000 + step as u64));
    let mut copy = None;
    while learner.step() < 3000 {
        if learner.step() == 1500 {
            copy = Some(Learner::from_state(&config, learner.state()).unwrap());
        }
        learner.train_step(&ARM, &target(learner.step()), &mut rng).unwrap();
    }
    // As accurate as f64 storage, within a few per cent.
    let f64_error = mean_error(&trained(3000, 1), 1);
    let f32_error = mean_error(&learner, 1);
    assert!((f32_error - f64_error).abs() < 0.05 * f64_error, "f32 {f32_error}, f64 {f64_error}");
    // Stored values are f32 values, so the state (in f64) restores them exactly.
    let mut resumed = copy.unwrap();
    while resumed.step() < 3000 {
        resumed.train_step(&ARM, &target(resumed.step()), &mut rng).unwrap();
    }
    assert_eq!(resumed.state(), learner.state());
}
