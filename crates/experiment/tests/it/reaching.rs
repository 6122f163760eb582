//! The reaching learner: short deterministic runs with asserted error bounds, and config
//! checks that name the field.

use experiment::{ExperimentConfig, LevelInit, Task, run};

use crate::{checked, config};

pub fn short(mut c: ExperimentConfig, steps: usize, cylinders: usize) -> ExperimentConfig {
    c.steps = steps;
    c.evaluation.every = steps / 4;
    c.evaluation.cylinders = cylinders;
    c.figures.snapshots.retain(|&s| s <= steps);
    c
}

#[test]
fn chapter12_learns_in_three_thousand_steps() {
    let c = short(config("chapter12"), 3000, 300);
    let report = run(&checked(&c), &mut |_| {}).unwrap();
    let first = &report.evaluations[0];
    let last = report.last();
    assert_eq!(report.evaluations.len(), 5);
    assert_eq!(last.step, 3000);
    assert!(first.position_pct > 20.0 && first.orientation_deg.unwrap() > 40.0, "{first:?}");
    // Measured: about 1.3 % and 5 degrees at 3000 steps with the schedule compressed to 3000.
    assert!(last.position_pct < 2.0, "{last:?}");
    assert!(last.orientation_deg.unwrap() < 7.0, "{last:?}");
    // The corrective move helps: the error after it is below the gross move's.
    assert!(last.position_m < last.gross_position_m);
    assert_eq!(report.skipped_steps, 0);
    // The book's test trial: the gross move and one correction.
    assert_eq!(last.moves_per_trial, 2.0);
    assert_eq!(report.snapshots.iter().map(|s| s.step).collect::<Vec<_>>(), vec![0, 1000, 3000]);
}

#[test]
fn chapter11_learns_in_three_thousand_steps() {
    let c = short(config("chapter11"), 3000, 300);
    assert_eq!(c.task, Task::Wrist);
    let report = run(&checked(&c), &mut |_| {}).unwrap();
    let last = report.last();
    assert!(last.orientation_deg.is_none());
    assert!(last.position_pct < 0.1, "{last:?}");
}

#[test]
fn a_three_level_hierarchy_learns() {
    let c = short(config("deep"), 3000, 300);
    assert_eq!(c.network.levels.len(), 3);
    let report = run(&checked(&c), &mut |_| {}).unwrap();
    let last = report.last();
    assert!(last.position_pct < 3.0, "{last:?}");
    assert!(last.orientation_deg.unwrap() < 10.0, "{last:?}");
}

#[test]
fn runs_are_deterministic_for_a_seed() {
    let c = short(config("chapter12"), 600, 100);
    let a = run(&checked(&c), &mut |_| {}).unwrap();
    let b = run(&checked(&c), &mut |_| {}).unwrap();
    assert_eq!(a.evaluations, b.evaluations);
    let mut other = c.clone();
    other.seed += 1;
    let d = run(&checked(&other), &mut |_| {}).unwrap();
    assert_ne!(a.last(), d.last());
}

#[test]
fn semantic_errors_name_the_field() {
    let check = |edit: &dyn Fn(&mut ExperimentConfig), path: &str| {
        let mut c = config("chapter12");
        edit(&mut c);
        let err = c.check().expect_err(path);
        assert_eq!(err.path, path, "{err}");
    };
    check(&|c| c.steps = 0, "steps");
    check(&|c| c.network.levels[1].shape = vec![3, 0], "network.levels[1].shape[1]");
    check(&|c| c.network.levels[1].input = 4..9, "network.levels[1].input");
    check(&|c| c.network.levels[0].rate = nested_som::Schedule::Constant(-1.0), "network.levels[0].rate");
    check(
        &|c| c.network.levels[1].init = LevelInit::Uniform { low: 1.0, high: -1.0 },
        "network.levels[1].init",
    );
    check(&|c| c.network.cutoff = 1.5, "network.cutoff");
    check(&|c| c.learner.matrix_std = 0.0, "learner.matrix_std");
    check(&|c| c.learner.initial_posture.pop().map_or((), |_| ()), "learner.initial_posture");
    check(&|c| c.learner.delta1 = f64::NAN, "learner.delta1");
    check(&|c| c.evaluation.every = 0, "evaluation.every");
    check(&|c| c.evaluation.cylinders = 0, "evaluation.cylinders");
    check(&|c| c.evaluation.corrections = 0, "evaluation.corrections");
    check(&|c| c.figures.snapshots = vec![20_000], "figures.snapshots[0]");
    check(&|c| c.figures.subnet = vec![4, 0, 0], "figures.subnet[0]");
    check(&|c| c.world.workspace.max.x = 2.0, "world.workspace");
    check(&|c| c.world.workspace.max.z = -1.0, "world.workspace.max.z");
    check(&|c| c.world.links.forearm = -0.5, "world.links.forearm");
    check(&|c| c.world.cylinder.length = 0.0, "world.cylinder.length");
    check(
        &|c| {
            // Camera 2 moved into the workspace, looking away from most of it.
            c.world.cameras[1].position = nalgebra::Point3::new(0.5, 0.0, 0.1);
            c.world.cameras[1].orientation = stereo::Orientation::LookAt {
                target: nalgebra::Point3::new(0.5, 1.0, 0.1),
                up: nalgebra::Vector3::z(),
            };
        },
        "world.cameras[1]",
    );
    check(&|c| c.world.cameras[0].focal = 0.0, "world.cameras[0]");
    check(&|c| c.task = Task::Wrist, "network.levels[1].input");
}

#[test]
fn the_chapter12_file_is_the_seed_experiment() {
    assert_eq!(config("chapter12"), ExperimentConfig::chapter12());
    ExperimentConfig::chapter12().check().unwrap();
}

#[test]
fn in_the_deep_hierarchy_the_coarsest_reference_point_beats_the_finest() {
    use nested_som::SharedSlice;
    let coarse = short(config("deep"), 4000, 300);
    assert_eq!(coarse.network.shared_slice, SharedSlice::Coarsest);
    let mut fine = coarse.clone();
    fine.network.shared_slice = SharedSlice::Finest;
    let a = run(&checked(&coarse), &mut |_| {}).unwrap();
    let b = run(&checked(&fine), &mut |_| {}).unwrap();
    // Measured over 10,000 steps, seeds 1-3: 0.59 % against 0.84 %.
    eprintln!("coarsest {} finest {}", a.last().position_pct, b.last().position_pct);
    assert!(a.last().position_pct < 0.9 * b.last().position_pct, "{:?} {:?}", a.last(), b.last());
}
