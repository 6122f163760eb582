//! The phases of a run of the book's arm with gripper, each a function: the special-end
//! calibration (with its agreement measured beside training), training with its tests, and
//! the grasp tests after it (the configured strategy, then the direct approach's own training
//! and grasps if asked). Each phase asks the observer whether it goes on, and a run stopped in
//! one resumes from the checkpoint at the end of training.

use grasp::{Approach, GraspStrategy, GripperPlant, World, grasp_stats_until};
use local_linear_map::{ControllerConfig, Learner};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

use crate::special_end::{special_end_rule, with_agreements};
use crate::threads::Helpers;
use crate::train::{Start, Trained, Training, train};
use crate::{Control, Evaluation, Event, Experiment, GraspResult, Outcome, RunError, RunOptions, test_set};

/// A run of the arm with gripper: calibration, training, grasp tests.
pub(crate) fn gripper<'a>(
    experiment: &'a Experiment,
    controller: &ControllerConfig<nalgebra::U8, nalgebra::U5>,
    from: Start,
    options: &RunOptions,
    helpers: &Helpers<'a>,
    snapshots: Vec<usize>,
    observer: &mut dyn FnMut(Event<'_>) -> Control,
) -> Result<Outcome, RunError> {
    let config = experiment.config();
    let (rule, calibration) = special_end_rule(experiment)?;
    // The rule's agreement with the branch is measured beside training.
    let (agreed, agreement) = std::sync::mpsc::channel();
    helpers.give(Box::new(move || {
        // The receiver waits for it below, unless the run stops first; a panic is passed on there.
        let ends = std::panic::catch_unwind(|| with_agreements(experiment, rule, calibration));
        let _ = agreed.send(ends);
    }));
    let slide = config.learner.slide;
    let slid_in = move |w: &'a World| GripperPlant::new(w, slide, rule);
    let scenes = experiment.worlds();
    let setup = Training { experiment, controller, scenes, plant: &slid_in, helpers, snapshots };
    let every = options.checkpoint_every;
    let trained = match config.learner.training {
        crate::Training::Reach => train(&setup, from, every, observer, &mut |l, w, c, rng| {
            l.train_step(&GripperPlant::new(w, slide, rule), c, rng)
        })?,
        crate::Training::Approach { gain } => train(&setup, from, every, observer, &mut |l, w, c, rng| {
            l.train_step_approach(
                &GripperPlant::new(w, slide, rule),
                &GripperPlant::new(w, 0.0, rule),
                gain,
                c,
                rng,
            )
        })?,
    };
    let (mut report, learner, end) = match trained {
        Trained::Finished(report, learner, end) => (*report, learner, end),
        Trained::Stopped(cp) => return Ok(Outcome::Stopped(cp)),
    };
    let ends = loop {
        if let Ok(ends) = agreement.try_recv() {
            break ends;
        }
        if !helpers.help() {
            break agreement.recv().expect("the agreement job sends once");
        }
    };
    report.special_end = Some(Box::new(ends.unwrap_or_else(|panic| std::panic::resume_unwind(panic))));
    if let Some(strategy) = experiment.grasp() {
        let grasps = Grasps { experiment, controller, strategy, rule, helpers };
        match grasps.run(&learner, report.last().clone(), observer)? {
            Some(results) => report.grasps = results,
            None => return Ok(Outcome::Stopped(Box::new(end.sealed()))),
        }
    }
    Ok(Outcome::Finished(Box::new(report)))
}

/// The grasp phase of a run: what it tests with.
struct Grasps<'s, 'a> {
    experiment: &'a Experiment,
    controller: &'s ControllerConfig<nalgebra::U8, nalgebra::U5>,
    strategy: &'a GraspStrategy,
    rule: grasp::EndRule,
    helpers: &'s Helpers<'a>,
}

impl<'a> Grasps<'_, 'a> {
    /// The grasp tests of the trained `learner` (whose final test is `network`), then, if the
    /// strategy asks, of the direct approach's own learner. `None` if the observer stopped
    /// the phase.
    fn run(
        &self,
        learner: &Learner<nalgebra::U8, nalgebra::U5>,
        network: Evaluation,
        observer: &mut dyn FnMut(Event<'_>) -> Control,
    ) -> Result<Option<Vec<GraspResult>>, RunError> {
        let (config, rule) = (self.experiment.config(), self.rule);
        // Grasps are tested in the world at the end of training.
        let world = &self.experiment.worlds().last().expect("a run has a world").1;
        let slid = GripperPlant::new(world, config.learner.slide, rule);
        let approach =
            if self.strategy.config().line_servo.is_some() { Approach::LineServo } else { Approach::SlidOut };
        let Some(slid_out) = self.test(learner, &slid, approach, network, observer) else { return Ok(None) };
        let mut results = vec![slid_out];
        if self.strategy.config().compare_direct {
            let phase = "the direct approach's training";
            if observer(Event::Phase(phase, 0, config.steps)) == Control::Stop {
                return Ok(None);
            }
            // The comparison network learns the gripper centre itself by reaching, with the same
            // controller; it trains to the end and is not checkpointed (it takes as long as the
            // main run and is deterministic).
            let centre_in = move |w: &'a World| GripperPlant::new(w, 0.0, rule);
            let direct = Training {
                experiment: self.experiment,
                controller: self.controller,
                scenes: self.experiment.worlds(),
                plant: &centre_in,
                helpers: self.helpers,
                snapshots: vec![config.steps],
            };
            // Its steps are not the run's: the observer is asked, every step, whether the phase
            // goes on.
            let mut ask = |e: Event<'_>| match e {
                Event::Step(step, steps) => observer(Event::Phase(phase, step, steps)),
                _ => Control::Continue,
            };
            let done = train(&direct, Start::Fresh, None, &mut ask, &mut |l, w, c, rng| {
                l.train_step(&GripperPlant::new(w, 0.0, rule), c, rng)
            })?;
            let Trained::Finished(direct_report, direct_learner, _) = done else { return Ok(None) };
            let centre = GripperPlant::new(world, 0.0, rule);
            let network = direct_report.last().clone();
            let Some(direct) = self.test(&direct_learner, &centre, Approach::Direct, network, observer)
            else {
                return Ok(None);
            };
            results.push(direct);
        }
        Ok(Some(results))
    }

    /// The grasp tests of one approach; the observer is asked before every grasp whether the
    /// phase goes on (`None` if not).
    fn test(
        &self,
        learner: &Learner<nalgebra::U8, nalgebra::U5>,
        slid: &GripperPlant<'_>,
        approach: Approach,
        network: Evaluation,
        observer: &mut dyn FnMut(Event<'_>) -> Control,
    ) -> Option<GraspResult> {
        let config = self.experiment.config();
        let world = &self.experiment.worlds().last().expect("a run has a world").1;
        let centre = GripperPlant::new(world, 0.0, self.rule);
        let tests = test_set(self.experiment);
        let mut rng = ChaCha8Rng::seed_from_u64(config.evaluation.seed.wrapping_add(1));
        let mut done = 0;
        let mut stop = || {
            done += 1;
            observer(Event::Phase("grasp tests", done - 1, tests.len())) == Control::Stop
        };
        let (stats, outcomes) = grasp_stats_until(
            learner,
            slid,
            &centre,
            world,
            self.strategy,
            approach,
            &tests,
            &mut rng,
            &mut stop,
        )?;
        let example = |want: bool| {
            tests
                .iter()
                .zip(&outcomes)
                .find_map(|(c, o)| o.as_ref().filter(|o| o.success == want).map(|o| (*c, o.clone())))
        };
        Some(GraspResult { stats, success_example: example(true), failure_example: example(false), network })
    }
}
