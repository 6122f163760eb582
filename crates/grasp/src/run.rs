//! The experiment: the training loop with tests every so many steps, learning paused
//! (Fig. 12.7), and snapshots of the network for Figs. 12.5 and 12.6.

use nested_som::NestedSom;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

use crate::checkpoint::{CHECKPOINT_VERSION, Checkpoint, LearnerState, RngState};
use crate::config::{ExperimentConfig, Task, Training};
use crate::strategy::{Approach, GraspOutcome, GraspStats, grasp_stats};
use crate::{ConfigError, Cylinder, GripperPlant, Learner, Plant, TrialError, World, WristPlant};

/// The mean errors of one test over the fixed test set.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Evaluation {
    /// Training steps taken before the test.
    pub step: usize,
    /// Mean positioning error after the gross move and the corrections, in metres.
    pub position_m: f64,
    /// The same in per cent of the workspace length.
    pub position_pct: f64,
    /// Mean orientation error after the corrections, in degrees (`None` without gripper).
    pub orientation_deg: Option<f64>,
    /// Mean positioning error after the gross move alone, in metres.
    pub gross_position_m: f64,
    /// Mean orientation error after the gross move alone, in degrees.
    pub gross_orientation_deg: Option<f64>,
    /// Per level, the mean distance of the test signals to their winners' weights.
    pub quantisation: Vec<f64>,
    /// Test cylinders that could not be carried out (not seen), left out of the means.
    pub failed: usize,
}

/// The network at one step, for the figures.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Snapshot {
    /// Training steps taken.
    pub step: usize,
    /// The nested map then.
    pub som: NestedSom,
}

/// Everything a run produced.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// The tests, in step order.
    pub evaluations: Vec<Evaluation>,
    /// The snapshots, in step order (the configured steps and the last).
    pub snapshots: Vec<Snapshot>,
    /// Training cylinders skipped because they could not be seen (not counted as steps).
    pub skipped_steps: usize,
    /// Grasp tests after training: the configured strategy, then the direct approach if asked.
    pub grasps: Vec<GraspResult>,
    /// The trained learner's state (network and outputs) at the end; `None` in the partial
    /// reports of a stopped run.
    pub learner: Option<LearnerState>,
}

/// The grasp tests of one strategy.
#[derive(Clone, Debug)]
pub struct GraspResult {
    /// The statistics over the test set.
    pub stats: GraspStats,
    /// The first successful grasp of the test set, if any, with its cylinder.
    pub success_example: Option<(Cylinder, GraspOutcome)>,
    /// The first failed grasp of the test set, if any, with its cylinder.
    pub failure_example: Option<(Cylinder, GraspOutcome)>,
    /// Final reaching test of the network this strategy used.
    pub network: Evaluation,
}

impl RunReport {
    /// The last test.
    ///
    /// # Panics
    /// Never for a report made by [`run`], which always tests at the end.
    #[must_use]
    pub fn last(&self) -> &Evaluation {
        self.evaluations.last().expect("a run always has a final test")
    }
}

/// Draws the fixed test set of an experiment.
#[must_use]
pub fn test_set(config: &ExperimentConfig, world: &World) -> Vec<Cylinder> {
    let mut rng = ChaCha8Rng::seed_from_u64(config.evaluation.seed);
    (0..config.evaluation.cylinders).map(|_| world.sample_cylinder(&mut rng)).collect()
}

/// Runs an experiment: initial state from `config.seed`, `config.steps` training steps, a test
/// before the first step, after every `evaluation.every` steps and after the last; then, if
/// configured, the grasp tests. `observer` is told of every finished step and every test.
/// Deterministic for a given config.
///
/// # Errors
/// If the config does not validate, or a thousand training cylinders in a row cannot be seen.
pub fn run(config: &ExperimentConfig, observer: &mut dyn FnMut(Event<'_>)) -> Result<RunReport, ConfigError> {
    let mut go_on = |e: Event<'_>| {
        observer(e);
        Control::Continue
    };
    match run_with_options(config, &RunOptions::default(), &mut go_on)? {
        Outcome::Finished(report) => Ok(report),
        Outcome::Stopped(_) => unreachable!("the observer never stops the run"),
    }
}

/// How to run an experiment (nothing here changes its results).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunOptions {
    /// Threads for the tests (1: all on the calling thread). Results are the same for any
    /// number.
    pub threads: usize,
    /// Offer a checkpoint ([`Event::Checkpoint`]) after every this many training steps.
    pub checkpoint_every: Option<usize>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self { threads: 1, checkpoint_every: None }
    }
}

/// What a run reports as it goes.
#[derive(Clone, Copy, Debug)]
pub enum Event<'a> {
    /// A training step finished: steps taken, steps in all. Answering [`Control::Stop`] stops
    /// the run with a checkpoint.
    Step(usize, usize),
    /// A test finished.
    Evaluated(&'a Evaluation),
    /// A checkpoint, offered every [`RunOptions::checkpoint_every`] steps.
    Checkpoint(&'a Checkpoint),
}

/// The observer's answer: go on, or stop at a checkpoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Go on.
    Continue,
    /// Stop after this step; the run returns [`Outcome::Stopped`].
    Stop,
}

/// How a run ended.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// All steps and tests done.
    Finished(RunReport),
    /// Stopped by the observer: everything needed to go on.
    Stopped(Box<Checkpoint>),
}

/// As [`run`], with options and an observer that may stop the run.
///
/// # Errors
/// As [`run`], and if the thread pool cannot be made.
pub fn run_with_options(
    config: &ExperimentConfig,
    options: &RunOptions,
    observer: &mut dyn FnMut(Event<'_>) -> Control,
) -> Result<Outcome, ConfigError> {
    config.validate()?;
    drive(config, None, options, observer)
}

/// Continues a run from a checkpoint; the result is the same as if it had never stopped.
///
/// # Errors
/// If the checkpoint does not validate or does not fit its config, and as [`run`].
pub fn resume(
    checkpoint: Checkpoint,
    options: &RunOptions,
    observer: &mut dyn FnMut(Event<'_>) -> Control,
) -> Result<Outcome, ConfigError> {
    checkpoint.validate()?;
    let config = checkpoint.config.clone();
    drive(&config, Some(checkpoint), options, observer)
}

fn drive(
    config: &ExperimentConfig,
    from: Option<Checkpoint>,
    options: &RunOptions,
    observer: &mut dyn FnMut(Event<'_>) -> Control,
) -> Result<Outcome, ConfigError> {
    if options.threads == 0 {
        return Err(ConfigError::new("threads", "must be at least 1"));
    }
    if options.checkpoint_every == Some(0) {
        return Err(ConfigError::new("checkpoint_every", "must be at least 1"));
    }
    let pool = if options.threads > 1 {
        Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(options.threads)
                .build()
                .map_err(|e| ConfigError::new("threads", e.to_string()))?,
        )
    } else {
        None
    };
    let pool = pool.as_ref();
    let every = options.checkpoint_every;
    let world = World::new(&config.world)?;
    match config.task {
        Task::Gripper => {
            let plant = |slide| GripperPlant {
                arm: world.arm(),
                rig: world.rig(),
                cylinder_length: world.cylinder().length,
                slide,
            };
            let (slid, centre) = (plant(config.learner.slide), plant(0.0));
            let trained = match config.learner.training {
                Training::Reach => {
                    train::<8, 5, _>(config, &world, &slid, pool, from, every, observer, &mut |l, c, rng| {
                        l.train_step(&slid, c, rng)
                    })?
                }
                Training::Approach { gain } => {
                    train::<8, 5, _>(config, &world, &slid, pool, from, every, observer, &mut |l, c, rng| {
                        l.train_step_approach(&slid, &centre, gain, c, rng)
                    })?
                }
            };
            let (mut report, learner) = match trained {
                Trained::Finished(report, learner) => (report, learner),
                Trained::Stopped(cp) => return Ok(Outcome::Stopped(cp)),
            };
            if let Some(grasp) = &config.grasp {
                let tests = test_set(config, &world);
                let result = |learner: &Learner<8, 5>, approach, network: Evaluation| {
                    let mut rng = ChaCha8Rng::seed_from_u64(config.evaluation.seed.wrapping_add(1));
                    let (stats, outcomes) =
                        grasp_stats(learner, &centre, &world, grasp, approach, &tests, &mut rng);
                    let example = |want: bool| {
                        tests.iter().zip(&outcomes).find_map(|(c, o)| {
                            o.as_ref().filter(|o| o.success == want).map(|o| (*c, o.clone()))
                        })
                    };
                    GraspResult {
                        stats,
                        success_example: example(true),
                        failure_example: example(false),
                        network,
                    }
                };
                report.grasps.push(result(&learner, Approach::SlidOut, report.last().clone()));
                if grasp.compare_direct {
                    // The comparison network trains to the end: it is not checkpointed (it
                    // takes as long as the main run and is deterministic).
                    let mut direct = config.clone();
                    direct.learner.slide = 0.0;
                    direct.learner.training = Training::Reach;
                    direct.grasp = None;
                    direct.figures.snapshots.clear();
                    let done = train::<8, 5, _>(
                        &direct,
                        &world,
                        &centre,
                        pool,
                        None,
                        None,
                        &mut |_| Control::Continue,
                        &mut |l, c, rng| l.train_step(&centre, c, rng),
                    )?;
                    let Trained::Finished(direct_report, direct_learner) = done else {
                        unreachable!("the comparison run is never stopped")
                    };
                    report.grasps.push(result(
                        &direct_learner,
                        Approach::Direct,
                        direct_report.last().clone(),
                    ));
                }
            }
            Ok(Outcome::Finished(report))
        }
        Task::Wrist => {
            let plant = WristPlant { arm: world.wrist_arm(), rig: world.rig() };
            match train::<4, 3, _>(config, &world, &plant, pool, from, every, observer, &mut |l, c, rng| {
                l.train_step(&plant, c, rng)
            })? {
                Trained::Finished(report, _) => Ok(Outcome::Finished(report)),
                Trained::Stopped(cp) => Ok(Outcome::Stopped(cp)),
            }
        }
    }
}

/// One training step of a learner on a cylinder.
type StepFn<'a, const IN: usize, const OUT: usize> =
    dyn FnMut(&mut Learner<IN, OUT>, &Cylinder, &mut ChaCha8Rng) -> Result<usize, TrialError> + 'a;

enum Trained<const IN: usize, const OUT: usize> {
    Finished(RunReport, Box<Learner<IN, OUT>>),
    Stopped(Box<Checkpoint>),
}

/// The training loop with its tests and snapshots, from the start or from a checkpoint.
#[allow(clippy::too_many_arguments)]
fn train<const IN: usize, const OUT: usize, P: Plant<IN, OUT> + Sync>(
    config: &ExperimentConfig,
    world: &World,
    plant: &P,
    pool: Option<&rayon::ThreadPool>,
    from: Option<Checkpoint>,
    checkpoint_every: Option<usize>,
    observer: &mut dyn FnMut(Event<'_>) -> Control,
    step_fn: &mut StepFn<'_, IN, OUT>,
) -> Result<Trained<IN, OUT>, ConfigError> {
    let tests = test_set(config, world);
    // Ideal cameras see a test cylinder the same way at every test: observe each once.
    let signals: Option<Vec<_>> = plant.observes_exactly().then(|| {
        let mut unused = ChaCha8Rng::seed_from_u64(0);
        tests.iter().map(|c| plant.target_signal(c, &mut unused).ok()).collect()
    });
    let mut snapshot_steps: Vec<usize> = config.figures.snapshots.clone();
    snapshot_steps.push(config.steps);
    snapshot_steps.sort_unstable();
    snapshot_steps.dedup();
    let test = |learner: &Learner<IN, OUT>,
                report: &mut RunReport,
                observer: &mut dyn FnMut(Event<'_>) -> Control| {
        let e = evaluate_with(learner, plant, world, &tests, signals.as_deref(), config, pool);
        observer(Event::Evaluated(&e));
        report.evaluations.push(e);
    };
    let snap = |learner: &Learner<IN, OUT>, report: &mut RunReport| {
        if snapshot_steps.binary_search(&learner.step()).is_ok() {
            report.snapshots.push(Snapshot { step: learner.step(), som: learner.som().clone() });
        }
    };
    let (mut learner, mut rng, mut report, mut unseen_in_a_row) = match from {
        None => {
            let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
            let learner = Learner::<IN, OUT>::new(config, world, plant, &mut rng)?;
            let mut report = RunReport {
                evaluations: Vec::new(),
                snapshots: Vec::new(),
                skipped_steps: 0,
                grasps: Vec::new(),
                learner: None,
            };
            test(&learner, &mut report, observer);
            snap(&learner, &mut report);
            (learner, rng, report, 0)
        }
        Some(cp) => {
            let learner = Learner::<IN, OUT>::from_state(config, cp.learner)?;
            let report = RunReport {
                evaluations: cp.evaluations,
                snapshots: cp.snapshots,
                skipped_steps: cp.skipped_steps,
                grasps: Vec::new(),
                learner: None,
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
        };
    while learner.step() < config.steps {
        let cylinder = world.sample_cylinder(&mut rng);
        match step_fn(&mut learner, &cylinder, &mut rng) {
            Ok(_) => unseen_in_a_row = 0,
            Err(e) => {
                report.skipped_steps += 1;
                unseen_in_a_row += 1;
                if unseen_in_a_row >= 1000 {
                    return Err(ConfigError::new(
                        "world",
                        format!("1000 training cylinders in a row not carried out: {e}"),
                    ));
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
                return Ok(Trained::Stopped(Box::new(checkpoint(&learner, &rng, &report, unseen_in_a_row))));
            }
            if checkpoint_every.is_some_and(|n| step % n == 0) {
                observer(Event::Checkpoint(&checkpoint(&learner, &rng, &report, unseen_in_a_row)));
            }
        }
    }
    report.learner = Some(learner.state());
    Ok(Trained::Finished(report, Box::new(learner)))
}

/// One test trial's numbers, for summing in test-set order.
#[derive(Clone, Copy)]
struct TrialRecord {
    position: f64,
    gross_position: f64,
    orientation: f64,
    gross_orientation: f64,
    quantisation: [f64; nested_som::MAX_DEPTH],
}

/// Tests `learner` on the cylinders `tests` with learning paused: the mean errors after the gross
/// move and after `evaluation.corrections` corrective moves, and the per-level quantisation error.
/// Trials run on `pool` if given; each trial draws camera noise from its own stream (the test
/// seed, the step and the trial's index), and the sums are taken in test-set order, so the result
/// does not depend on the number of threads.
pub fn evaluate<const IN: usize, const OUT: usize, P: Plant<IN, OUT> + Sync>(
    learner: &Learner<IN, OUT>,
    plant: &P,
    world: &World,
    tests: &[Cylinder],
    config: &ExperimentConfig,
    pool: Option<&rayon::ThreadPool>,
) -> Evaluation {
    evaluate_with(learner, plant, world, tests, None, config, pool)
}

/// As [`evaluate`], with the test cylinders' target signals observed beforehand (`None` for a
/// cylinder the cameras cannot see), for exact cameras.
fn evaluate_with<const IN: usize, const OUT: usize, P: Plant<IN, OUT> + Sync>(
    learner: &Learner<IN, OUT>,
    plant: &P,
    world: &World,
    tests: &[Cylinder],
    signals: Option<&[Option<nalgebra::SVector<f64, IN>>]>,
    config: &ExperimentConfig,
    pool: Option<&rayon::ThreadPool>,
) -> Evaluation {
    let depth = learner.som().depth();
    let seed = config.evaluation.seed ^ (learner.step() as u64).rotate_left(32);
    // Camera noise in tests comes from streams of its own (one per trial), so tests never disturb
    // training and do not depend on the order trials run in. Exact cameras draw nothing: their
    // trials share one generator.
    let exact = signals.is_some();
    let one = |shared: &mut ChaCha8Rng, (i, cylinder): (usize, &Cylinder)| -> Option<TrialRecord> {
        let mut own;
        let rng = if exact {
            shared
        } else {
            own = ChaCha8Rng::seed_from_u64(seed);
            own.set_stream(i as u64);
            &mut own
        };
        let corrections = config.evaluation.corrections;
        let outcome = match signals {
            Some(signals) => learner.trial_from(plant, cylinder, signals[i].as_ref()?, corrections, rng),
            None => learner.trial(plant, cylinder, corrections, rng),
        }
        .ok()?;
        let mut quantisation = [0.0; nested_som::MAX_DEPTH];
        for (k, q) in quantisation.iter_mut().enumerate().take(depth) {
            *q = learner.som().distance(k, outcome.winner.node(k), outcome.target.as_slice());
        }
        Some(TrialRecord {
            position: outcome.error.position,
            gross_position: outcome.gross_error.position,
            orientation: outcome.error.orientation_deg.unwrap_or(0.0),
            gross_orientation: outcome.gross_error.orientation_deg.unwrap_or(0.0),
            quantisation,
        })
    };
    let records: Vec<Option<TrialRecord>> = match pool {
        Some(pool) => {
            use rayon::prelude::*;
            pool.install(|| {
                tests.par_iter().enumerate().map_init(|| ChaCha8Rng::seed_from_u64(seed), one).collect()
            })
        }
        None => {
            let mut shared = ChaCha8Rng::seed_from_u64(seed);
            tests.iter().enumerate().map(|t| one(&mut shared, t)).collect()
        }
    };
    let mut quantisation = vec![0.0; depth];
    let (mut pos, mut ori, mut gpos, mut gori, mut n, mut failed) = (0.0, 0.0, 0.0, 0.0, 0usize, 0usize);
    for r in &records {
        let Some(r) = r else {
            failed += 1;
            continue;
        };
        n += 1;
        pos += r.position;
        gpos += r.gross_position;
        ori += r.orientation;
        gori += r.gross_orientation;
        for (q, v) in quantisation.iter_mut().zip(&r.quantisation) {
            *q += v;
        }
    }
    let n_f = n as f64;
    let has_orientation = config.task == Task::Gripper;
    Evaluation {
        step: learner.step(),
        position_m: pos / n_f,
        position_pct: 100.0 * pos / n_f / world.workspace().length(),
        orientation_deg: has_orientation.then_some(ori / n_f),
        gross_position_m: gpos / n_f,
        gross_orientation_deg: has_orientation.then_some(gori / n_f),
        quantisation: quantisation.into_iter().map(|q| q / n_f).collect(),
        failed,
    }
}
