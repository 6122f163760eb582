//! Tests beside training: a run on several threads (training on one, the tests in chunks on
//! the others) reports exactly what it reports on one, tells its observer of every test in
//! order, and stops, checkpoints and resumes as exactly.

use experiment::{
    Change, Control, Evaluation, Event, ExperimentConfig, Outcome, RunOptions, RunReport, WorldChange,
    resume, run_with_options,
};

use crate::reaching::short;
use crate::{checked, config};

/// Chapter 12 shortened, with camera noise (drawn in the tests too), errors after several
/// numbers of corrections, a change of the world half way and tests of 600 cylinders (three
/// chunks each).
fn busy() -> ExperimentConfig {
    let mut c = short(config("chapter12"), 800, 600);
    c.evaluation.every = 50;
    c.evaluation.report_corrections = vec![1, 3];
    c.world.cameras[0].noise_sigma = 1e-3;
    c.changes = vec![Change { at_step: 410, change: WorldChange::Focal { camera: 1, scale: 0.95 } }];
    c
}

/// A run to its end on `threads` threads, and the tests its observer was told of.
fn on(c: &ExperimentConfig, threads: usize, checkpoint_every: Option<usize>) -> (RunReport, Vec<Evaluation>) {
    let mut told = Vec::new();
    let outcome = run_with_options(&checked(c), &RunOptions { threads, checkpoint_every }, &mut |e| {
        if let Event::Evaluated(e) = e {
            told.push(e.clone());
        }
        Control::Continue
    })
    .unwrap();
    let Outcome::Finished(report) = outcome else { panic!("the run stopped") };
    (*report, told)
}

#[test]
fn any_number_of_threads_gives_the_same_report_and_events() {
    let c = busy();
    let (one, told_one) = on(&c, 1, None);
    // Tests every 50 steps and one before the first, and at the change's step one in the old
    // world and one in the new.
    assert_eq!(one.evaluations.len(), 800 / 50 + 3);
    assert_eq!(one.evaluations.iter().filter(|e| e.world == 1).count(), 800 / 50 - 8 + 1);
    assert!(one.evaluations.iter().all(|e| e.by_corrections.len() == 2));
    assert_eq!(told_one, one.evaluations);
    for threads in [2, 3] {
        let (many, told) = on(&c, threads, None);
        assert_eq!(many.evaluations, one.evaluations, "{threads} threads");
        assert_eq!(told, one.evaluations, "{threads} threads: every test told, in order");
        assert_eq!(many.learner, one.learner, "{threads} threads");
        assert_eq!(many.snapshots, one.snapshots, "{threads} threads");
        assert_eq!(many.special_end, one.special_end, "{threads} threads");
    }
}

#[test]
fn checkpoints_beside_training_hold_every_test_so_far_and_resume_exactly() {
    let c = busy();
    let (whole, _) = on(&c, 1, None);
    let mut offered = Vec::new();
    let outcome =
        run_with_options(&checked(&c), &RunOptions { threads: 2, checkpoint_every: Some(300) }, &mut |e| {
            if let Event::Checkpoint(cp) = e {
                offered.push(cp.clone());
            }
            Control::Continue
        })
        .unwrap();
    assert!(matches!(outcome, Outcome::Finished(_)));
    assert_eq!(offered.iter().map(|cp| cp.learner.step).collect::<Vec<_>>(), [300, 600]);
    for cp in &offered {
        let step = cp.learner.step;
        let so_far: Vec<_> = whole.evaluations.iter().filter(|e| e.step <= step).cloned().collect();
        assert_eq!(cp.evaluations, so_far, "the checkpoint at {step} holds every test up to it");
    }
    let options = RunOptions { threads: 2, checkpoint_every: None };
    let Outcome::Finished(resumed) =
        resume(offered[0].clone().check().unwrap(), &options, &mut |_| Control::Continue).unwrap()
    else {
        panic!("the resumed run stopped")
    };
    assert_eq!(resumed.evaluations, whole.evaluations);
    assert_eq!(resumed.learner, whole.learner);
}

#[test]
fn a_run_stopped_beside_its_tests_resumes_to_the_same_end() {
    let c = busy();
    let (whole, _) = on(&c, 1, None);
    let options = RunOptions { threads: 2, checkpoint_every: None };
    let stopped = run_with_options(&checked(&c), &options, &mut |e| match e {
        Event::Step(523, _) => Control::Stop,
        _ => Control::Continue,
    })
    .unwrap();
    let Outcome::Stopped(cp) = stopped else { panic!("expected a stop") };
    assert_eq!(cp.learner.step, 523);
    let so_far: Vec<_> = whole.evaluations.iter().filter(|e| e.step <= 523).cloned().collect();
    assert_eq!(cp.evaluations, so_far, "the tests given before the stop are all in the checkpoint");
    let Outcome::Finished(resumed) =
        resume(cp.check().unwrap(), &options, &mut |_| Control::Continue).unwrap()
    else {
        panic!("the resumed run stopped")
    };
    assert_eq!(resumed.evaluations, whole.evaluations);
    assert_eq!(resumed.learner, whole.learner);
}
