//! Changes of the world during a run: the learner goes on learning through them and recovers;
//! a run from a learned state; the remedy's schedule restart.

use experiment::{Change, Link, WorldChange, adaptation, run, run_from_state};

use crate::reaching::short;
use crate::{checked, config};

/// Chapter 12 shortened to 3000 steps of schedule, then 1500 more after a change.
fn changed(change: WorldChange) -> experiment::ExperimentConfig {
    let mut c = short(config("chapter12"), 4500, 300);
    c.schedule_steps = Some(3000);
    c.evaluation.every = 100;
    c.changes = vec![Change { at_step: 3000, change }];
    c
}

#[test]
fn after_a_longer_forearm_the_error_jumps_and_falls_again() {
    let c = changed(WorldChange::Link { link: Link::Forearm, scale: 1.1 });
    let report = run(&checked(&c), &mut |_| {}).unwrap();
    // Tests at step 3000 in the old world and in the new one, tagged.
    let at: Vec<_> = report.evaluations.iter().filter(|e| e.step == 3000).collect();
    assert_eq!(at.iter().map(|e| e.world).collect::<Vec<_>>(), [0, 1]);
    let a = &adaptation(&report.evaluations, &c.changes)[0];
    assert!(a.error_after > 1.3 * a.error_before, "{a:?}");
    // Training goes on through the change and the error falls below the error just after it.
    assert!(a.error_end < 0.8 * a.error_after, "{a:?}");
    assert!(a.error_best_after < a.error_after);
}

#[test]
fn camera_changes_are_recovered_and_leave_the_other_camera_alone() {
    for change in [
        WorldChange::MoveCamera { camera: 0, by: nalgebra::Vector3::new(0.1, 0.0, 0.0), turn_deg: 5.0 },
        WorldChange::Focal { camera: 1, scale: 0.9 },
    ] {
        let c = changed(change);
        let e = checked(&c);
        let (before, after) = (&e.worlds()[0].1, &e.worlds()[1].1);
        let moved = usize::from(matches!(change, WorldChange::Focal { .. }));
        assert_eq!(before.rig().cameras()[1 - moved], after.rig().cameras()[1 - moved]);
        assert_ne!(before.rig().cameras()[moved], after.rig().cameras()[moved]);
        let report = run(&e, &mut |_| {}).unwrap();
        let a = &adaptation(&report.evaluations, &c.changes)[0];
        assert!(a.error_after > a.error_before, "{a:?}");
        assert!(a.recovery_steps.is_some(), "{a:?}");
        assert!(a.error_end < a.error_after, "{a:?}");
    }
}

#[test]
fn a_run_from_a_learned_state_goes_on_from_its_step() {
    let base = short(config("chapter12"), 3000, 200);
    let trained = run(&checked(&base), &mut |_| {}).unwrap();
    let mut c = changed(WorldChange::GripperOffset { centre_offset: 0.06 });
    c.evaluation.cylinders = 200;
    let e = checked(&c);
    let outcome = run_from_state(&e, trained.learner.clone().unwrap(), &Default::default(), &mut |_| {
        experiment::Control::Continue
    })
    .unwrap();
    let experiment::Outcome::Finished(report) = outcome else { panic!("finished") };
    // It starts where the other run ended: the same error, at step 3000.
    let first = &report.evaluations[0];
    assert_eq!((first.step, first.world), (3000, 0));
    assert!((first.position_pct - trained.last().position_pct).abs() < 1e-12);
    assert_eq!(report.last().step, 4500);
}

#[test]
fn the_remedy_restarts_the_schedules_after_a_change_and_not_before() {
    let mut c = config("adapt_forearm");
    assert!(c.learner.remedy.is_some());
    c.evaluation.cylinders = 300;
    let report = run(&checked(&c), &mut |_| {}).unwrap();
    assert!(!report.restarts.is_empty(), "no restart");
    assert!(report.restarts.iter().all(|&s| s > 10_000), "{:?}", report.restarts);
    let a = &adaptation(&report.evaluations, &c.changes)[0];
    // Measured over 1000 test cylinders, seeds 1-3: recovered in 400 / 500 / 950 steps.
    assert!(a.recovery_steps.is_some_and(|s| s <= 1000), "{a:?}");
    assert!(a.error_end < 0.6 * a.error_after, "{a:?}");
}

#[test]
fn the_floor_is_exact_without_noise_and_the_learner_stays_near_it_with_noise() {
    let mut c = short(config("chapter12"), 3000, 200);
    let exact = experiment::floor(&checked(&c), 1).unwrap();
    // Not quite 0: a bar and the gripper's lights, of other lengths, have slightly different
    // image directions in perspective (4 micrometres, 0.007 degrees).
    assert!(exact[1].position_m < 2e-5 && exact[1].orientation_deg.unwrap() < 0.05, "{exact:?}");
    for camera in &mut c.world.cameras {
        camera.noise_sigma = 0.0075;
    }
    let noisy = checked(&c);
    let floor = experiment::floor(&noisy, 3).unwrap();
    assert_eq!(floor.len(), 4);
    // Measured over 1000 cylinders: 0.94 % after one correction, 0.88 % after three.
    assert!((0.5..1.5).contains(&floor[1].position_pct_of_workspace), "{:?}", floor[1]);
    assert!(floor[3].position_m < floor[1].position_m, "{floor:?}");
    let report = run(&noisy, &mut |_| {}).unwrap();
    let ratio = report.last().position_pct / floor[1].position_pct_of_workspace;
    // Measured after 10,000 steps: 1.21.
    assert!(ratio < 2.5, "{ratio}");
}
