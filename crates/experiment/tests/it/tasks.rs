//! The tasks beyond the book's: planar arms and URDF chains learn through the same pipeline
//! (short deterministic runs with asserted error bounds, every seed), stop and resume exactly,
//! and their configs are checked with the field named.

use experiment::tasks::{Limits, Links, Sensing};
use experiment::{
    Control, Event, ExperimentConfig, Outcome, RunOptions, Task, resume, run, run_with_options,
};

use crate::reaching::short;
use crate::{checked, config};

fn planar(c: &mut ExperimentConfig) -> &mut experiment::tasks::PlanarParams {
    let Task::Planar(p) = &mut c.task else { panic!("a planar config") };
    p
}

#[test]
fn a_redundant_planar_arm_learns_in_every_seed() {
    // Measured at 1500 steps (the schedules compressed to them), 200 test targets: 0.025 % to
    // 0.033 % of the reach after one correction for seeds 1 to 4.
    for seed in 1..=4 {
        let mut c = short(config("planar20"), 1500, 200);
        c.seed = seed;
        let report = run(&checked(&c), &mut |_| {}).unwrap();
        let (first, last) = (&report.evaluations[0], report.last());
        assert!(first.position_pct > 5.0, "seed {seed}: {first:?}");
        assert!(last.position_pct < 0.1, "seed {seed}: {last:?}");
        assert!(last.orientation_deg.is_none());
        // Ten backtracked corrections end no farther than one.
        let k = |n: usize| {
            last.by_corrections.iter().find(|e| e.corrections == n).unwrap().position_pct_of_workspace
        };
        assert!(k(10) <= k(1) + 1e-12, "seed {seed}: {:?}", last.by_corrections);
        // Every tried move counted: the gross move and ten corrections of up to five tries
        // each, and a move back after a rejected last try.
        assert!((11.0..=52.0).contains(&last.moves_per_trial), "seed {seed}: {} moves", last.moves_per_trial);
    }
}

#[test]
fn fifty_links_learn_and_the_signal_is_two_dimensional() {
    let c = short(config("planar50"), 1500, 200);
    let experiment = checked(&c);
    assert_eq!((experiment.input_dim(), experiment.joints()), (2, 50));
    let report = run(&experiment, &mut |_| {}).unwrap();
    assert!(report.last().position_pct < 0.2, "{:?}", report.last());
}

#[test]
fn a_planar_arm_seen_by_cameras_learns() {
    let mut c = short(config("planar3"), 2000, 200);
    planar(&mut c).sensing = Sensing::Cameras;
    // The cameras look down on the arm's plane, from above its targets.
    for (camera, x) in c.world.cameras.iter_mut().zip([-0.4, 0.4]) {
        camera.position = nalgebra::Point3::new(x, 0.6, 1.5);
        camera.orientation = stereo::Orientation::LookAt {
            target: nalgebra::Point3::new(0.0, 0.6, 0.0),
            up: nalgebra::Vector3::y(),
        };
    }
    let c = ExperimentConfig {
        network: {
            let mut n = c.network.clone();
            n.levels[0].input = 0..4;
            n
        },
        ..c
    };
    let experiment = checked(&c);
    assert_eq!(experiment.input_dim(), 4);
    let report = run(&experiment, &mut |_| {}).unwrap();
    assert!(report.last().position_pct < 0.5, "{:?}", report.last());
}

#[test]
fn a_urdf_arm_learns_position_and_orientation() {
    let c = short(config("ur5"), 2000, 200);
    let experiment = checked(&c);
    assert_eq!((experiment.input_dim(), experiment.joints()), (8, 6));
    let report = run(&experiment, &mut |_| {}).unwrap();
    let (first, last) = (&report.evaluations[0], report.last());
    assert!(first.position_pct > 20.0 && first.orientation_deg.unwrap() > 30.0, "{first:?}");
    assert!(last.position_pct < first.position_pct / 3.0, "{last:?}");
    assert!(last.orientation_deg.unwrap() < first.orientation_deg.unwrap() / 2.0, "{last:?}");
    assert_eq!(report.skipped_steps, 0);
}

#[test]
fn planar_and_urdf_runs_stop_and_resume_exactly() {
    for (name, k) in [("planar20", 217), ("panda", 301)] {
        let c = short(config(name), 600, 100);
        let options = RunOptions { threads: 2, checkpoint_every: None };
        let Outcome::Finished(whole) =
            run_with_options(&checked(&c), &options, &mut |_| Control::Continue).unwrap()
        else {
            panic!("{name}: finished")
        };
        let stopped = run_with_options(&checked(&c), &options, &mut |e| match e {
            Event::Step(step, _) if step == k => Control::Stop,
            _ => Control::Continue,
        })
        .unwrap();
        let Outcome::Stopped(cp) = stopped else { panic!("{name}: a stop at step {k}") };
        let back: experiment::Checkpoint =
            serde_json::from_str(&serde_json::to_string(&*cp).unwrap()).unwrap();
        let Outcome::Finished(resumed) =
            resume(back.check().unwrap(), &options, &mut |_| Control::Continue).unwrap()
        else {
            panic!("{name}: resumed to the end")
        };
        assert_eq!(resumed.evaluations, whole.evaluations, "{name}");
        assert_eq!(resumed.learner, whole.learner, "{name}");
    }
}

fn urdf(c: &mut ExperimentConfig) -> &mut experiment::tasks::UrdfParams {
    let Task::Urdf(u) = &mut c.task else { panic!("a URDF config") };
    u
}

/// The field a check of `c` refuses.
fn refused(c: ExperimentConfig) -> String {
    match c.check() {
        Ok(_) => panic!("checks"),
        Err(e) => format!("{}: {}", e.path, e.message),
    }
}

#[test]
fn planar_configs_are_checked_with_the_field_named() {
    let base = config("planar20");
    let with = |f: &dyn Fn(&mut ExperimentConfig)| {
        let mut c = base.clone();
        f(&mut c);
        refused(c)
    };
    let e = with(&|c| planar(c).links = Links::Equal { count: 1, reach: 1.0 });
    assert!(e.starts_with("task.links: 1 links"), "{e}");
    let e = with(&|c| planar(c).links = Links::Equal { count: 101, reach: 1.0 });
    assert!(e.starts_with("task.links: 101 links"), "{e}");
    let e = with(&|c| planar(c).links = Links::Equal { count: 20, reach: f64::NAN });
    assert!(e.starts_with("task.links.reach"), "{e}");
    let e = with(&|c| planar(c).links = Links::Lengths(vec![0.5; 19].into_iter().chain([-0.1]).collect()));
    assert!(e.starts_with("task.links"), "{e}");
    let e = with(&|c| planar(c).limits = Limits::All { low: 1.0, high: -1.0 });
    assert!(e.starts_with("task.limits"), "{e}");
    let e = with(&|c| planar(c).limits = Limits::All { low: f64::NAN, high: 1.0 });
    assert!(e.starts_with("task.limits"), "{e}");
    let e = with(&|c| planar(c).limits = Limits::Each(vec![(-1.0, 1.0); 3]));
    assert!(e.starts_with("task.limits"), "{e}");
    let e = with(&|c| planar(c).targets.max = (0.3, 1.2));
    assert!(
        e.starts_with("task.targets: corner (-0.3, 1.2)") && e.contains("outside the arm's reach"),
        "{e}"
    );
    let e = with(&|c| planar(c).targets.min = (0.5, 0.9));
    assert!(e.starts_with("task.targets: x from 0.5 to 0.3"), "{e}");
    let e = with(&|c| c.learner.initial_posture.truncate(19));
    assert!(e.starts_with("learner.initial_posture: 19 angles for an arm of 20 joints"), "{e}");
    let e = with(&|c| c.learner.slide = 0.1);
    assert!(e.starts_with("learner.slide"), "{e}");
    let e = with(&|c| c.learner.training = experiment::Training::Approach { gain: 0.5 });
    assert!(e.starts_with("learner.training"), "{e}");
    let e = with(&|c| c.grasp = config("grasp").grasp);
    assert!(e.starts_with("grasp"), "{e}");
    let e = with(&|c| c.changes = config("adapt_forearm").changes);
    assert!(e.starts_with("changes: world changes apply to the book's arms"), "{e}");
    let e = with(&|c| c.learner.exploration = -1.0);
    assert!(e.starts_with("learner.exploration"), "{e}");
    let e = with(&|c| c.learner.dv_damping = f64::INFINITY);
    assert!(e.starts_with("learner.dv_damping"), "{e}");
}

#[test]
fn urdf_configs_are_checked_with_the_field_named() {
    let base = config("panda");
    let with = |f: &dyn Fn(&mut ExperimentConfig)| {
        let mut c = base.clone();
        f(&mut c);
        refused(c)
    };
    let e = with(&|c| urdf(c).file = "no/such/robot.urdf".into());
    assert!(e.starts_with("task.file: no/such/robot.urdf"), "{e}");
    let e = with(&|c| urdf(c).tool_link = "panda_link99".into());
    assert!(e.starts_with("task.file") && e.contains("panda_link99"), "{e}");
    let e = with(&|c| urdf(c).tool_axis = (0.0, 0.0, 0.0));
    assert!(e.starts_with("task.tool_axis"), "{e}");
    let e = with(&|c| urdf(c).tool_offset = (f64::NAN, 0.0, 0.0));
    assert!(e.starts_with("task.tool_offset"), "{e}");
    let e = with(&|c| urdf(c).light_offset = 0.0);
    assert!(e.starts_with("task.light_offset"), "{e}");
    let e = with(&|c| c.learner.initial_posture.push(0.0));
    assert!(e.starts_with("learner.initial_posture: 8 angles for a chain of 7 joints"), "{e}");
    let e = with(&|c| c.learner.initial_posture[3] = 0.5);
    assert!(e.starts_with("learner.initial_posture[3]: 0.5 is outside"), "{e}");
    let e = with(&|c| c.world.workspace.max.x = 3.0);
    assert!(e.starts_with("world.workspace: corner"), "{e}");
    // A URDF that is not one: the file, the line and what is wrong are named.
    let dir = std::env::temp_dir().join(format!("visuomotor-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.urdf");
    std::fs::write(&bad, "<robot name=\"x\"><link name=\"a\"/><joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>").unwrap();
    let e = with(&|c| {
        urdf(c).file = bad.clone();
        urdf(c).tool_link = "b".into();
    });
    assert!(e.starts_with("task.file") && e.contains("bad.urdf"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
