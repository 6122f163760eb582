//! **The trial loop**: training steps on random cylinders, a test every so many steps with
//! learning paused, snapshots for the figures and checkpoints, from the start or from a
//! checkpoint.

use grasp::{Cylinder, TrialError, WorldPlant};
use local_linear_map::{ControllerConfig, Learner};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

use crate::checkpoint::{CHECKPOINT_VERSION, Checkpoint, RngState};
use crate::evaluate::{evaluate_with, exact_signals};
use crate::{Control, Event, Experiment, RunError, RunReport, Snapshot, test_set};

/// Training cylinders in a row that may fail (not seen) before a run gives up.
pub const MAX_UNSEEN_IN_A_ROW: usize = 1000;

/// One training step of a learner on a cylinder.
pub(crate) type StepFn<'a, const IN: usize, const OUT: usize> =
    dyn FnMut(&mut Learner<IN, OUT>, &Cylinder, &mut ChaCha8Rng) -> Result<usize, TrialError> + 'a;

/// What a training loop runs on.
pub(crate) struct Training<'a, const IN: usize, const OUT: usize, P> {
    pub(crate) experiment: &'a Experiment,
    pub(crate) controller: &'a ControllerConfig<IN, OUT>,
    /// The plant tests observe (the learned point's).
    pub(crate) plant: &'a P,
    pub(crate) pool: Option<&'a rayon::ThreadPool>,
    /// Steps after which the network is kept for the figures, sorted, the last step included.
    pub(crate) snapshots: Vec<usize>,
}

pub(crate) enum Trained<const IN: usize, const OUT: usize> {
    /// Training done: the report, the learner, and a checkpoint at the end (not sealed yet),
    /// from which a run stopped in a later phase resumes.
    Finished(RunReport, Box<Learner<IN, OUT>>, Box<Checkpoint>),
    Stopped(Box<Checkpoint>),
}

/// The training loop with its tests and snapshots, from the start or from a checkpoint.
pub(crate) fn train<const IN: usize, const OUT: usize, P: WorldPlant<IN, OUT> + Sync>(
    setup: &Training<'_, IN, OUT, P>,
    from: Option<Checkpoint>,
    checkpoint_every: Option<usize>,
    observer: &mut dyn FnMut(Event<'_>) -> Control,
    step_fn: &mut StepFn<'_, IN, OUT>,
) -> Result<Trained<IN, OUT>, RunError> {
    let Training { experiment, controller, plant, pool, snapshots } = setup;
    let config = experiment.config();
    let world = experiment.world();
    let tests = test_set(experiment);
    let signals = exact_signals(*plant, &tests);
    let has_orientation = config.task.has_orientation();
    let test = |learner: &Learner<IN, OUT>,
                report: &mut RunReport,
                observer: &mut dyn FnMut(Event<'_>) -> Control| {
        let e = evaluate_with(
            learner,
            *plant,
            world,
            &tests,
            signals.as_deref(),
            &config.evaluation,
            has_orientation,
            *pool,
        );
        observer(Event::Evaluated(&e));
        report.evaluations.push(e);
    };
    let snap = |learner: &Learner<IN, OUT>, report: &mut RunReport| {
        if snapshots.binary_search(&learner.step()).is_ok() {
            report.snapshots.push(Snapshot { step: learner.step(), som: learner.som().clone() });
        }
    };
    let (mut learner, mut rng, mut report, mut unseen_in_a_row) = match from {
        None => {
            let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
            let learner =
                Learner::<IN, OUT>::new(controller, *plant, |rng| world.sample_cylinder(rng), &mut rng)
                    .map_err(|e| RunError::Init(e.to_string()))?;
            let mut report = RunReport {
                evaluations: Vec::new(),
                snapshots: Vec::new(),
                skipped_steps: 0,
                grasps: Vec::new(),
                learner: None,
                special_end: None,
            };
            test(&learner, &mut report, observer);
            snap(&learner, &mut report);
            (learner, rng, report, 0)
        }
        Some(cp) => {
            let learner = Learner::<IN, OUT>::from_state(controller, cp.learner)
                .map_err(|e| RunError::State(e.under("learner")))?;
            let report = RunReport {
                evaluations: cp.evaluations,
                snapshots: cp.snapshots,
                skipped_steps: cp.skipped_steps,
                grasps: Vec::new(),
                learner: None,
                special_end: None,
            };
            (learner, cp.rng.restore(), report, cp.unseen_in_a_row)
        }
    };
    let checkpoint =
        |learner: &Learner<IN, OUT>, rng: &ChaCha8Rng, report: &RunReport, unseen: usize| Checkpoint {
            format_version: CHECKPOINT_VERSION,
            config: config.clone(),
            learner: learner.state(),
            rng: RngState::capture(rng),
            evaluations: report.evaluations.clone(),
            snapshots: report.snapshots.clone(),
            skipped_steps: report.skipped_steps,
            unseen_in_a_row: unseen,
            options: None,
            seal: None,
        };
    while learner.step() < config.steps {
        let cylinder = world.sample_cylinder(&mut rng);
        match step_fn(&mut learner, &cylinder, &mut rng) {
            Ok(_) => unseen_in_a_row = 0,
            Err(e) => {
                report.skipped_steps += 1;
                unseen_in_a_row += 1;
                if unseen_in_a_row >= MAX_UNSEEN_IN_A_ROW {
                    return Err(RunError::Unseen { in_a_row: unseen_in_a_row, last: e.to_string() });
                }
                continue;
            }
        }
        let step = learner.step();
        let control = observer(Event::Step(step, config.steps));
        if step % config.evaluation.every == 0 || step == config.steps {
            test(&learner, &mut report, observer);
        }
        snap(&learner, &mut report);
        if step < config.steps {
            if control == Control::Stop {
                return Ok(Trained::Stopped(Box::new(
                    checkpoint(&learner, &rng, &report, unseen_in_a_row).sealed(),
                )));
            }
            if checkpoint_every.is_some_and(|n| step % n == 0) {
                observer(Event::Checkpoint(&checkpoint(&learner, &rng, &report, unseen_in_a_row).sealed()));
            }
        }
    }
    let end = Box::new(checkpoint(&learner, &rng, &report, unseen_in_a_row));
    report.learner = Some(learner.state());
    Ok(Trained::Finished(report, Box::new(learner), end))
}
