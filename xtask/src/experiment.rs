//! `cargo xtask run CONFIG` and `cargo xtask resume DIR`: parse and check the experiment, run
//! it with checkpoints and Ctrl-C handling, write its results.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use experiment::limits::{Budget, check_checkpoints, check_threads};
use experiment::{Control, Event, Experiment, LoadError, Outcome, RunError, RunOptions, StoredOptions};

use crate::Failure;
use crate::files::{Claim, ClaimMode, write_atomic};

/// Name of the checkpoint file in a results folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.json";

/// A resumed run's checkpoint interval, as its checkpoint names it.
const STORED_EVERY: &str = "checkpoint.json: options.checkpoint_every";

/// Name of the trained learner's file in a results folder.
pub const LEARNER_FILE: &str = "learner.json";

/// `cargo xtask run [CONFIG] [--out DIR] [--seed N] [--steps N] ...`.
#[derive(Debug, clap::Args)]
pub struct Run {
    /// The experiment file.
    #[arg(default_value = "configs/chapter12.ron")]
    config: PathBuf,
    /// Results folder (default: results/NAME-seedN).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Seed of the network and the training cylinders, instead of the file's.
    #[arg(long)]
    seed: Option<u64>,
    /// Number of training steps, instead of the file's (the schedules then run over these).
    #[arg(long)]
    steps: Option<usize>,
    /// Replace an existing results folder's contents.
    #[arg(long)]
    force: bool,
    /// The longest the run may be estimated to take, in seconds (the estimate is pessimistic,
    /// about four times the time taken on a 2-core machine); raise it for long runs.
    #[arg(long, value_name = "SECONDS", default_value_t = experiment::limits::MAX_SECONDS)]
    time_budget: f64,
    /// Start from the trained learner of another run's results folder (its `learner.json`, of
    /// the same network) at its step, instead of the initial state: to watch a trained learner
    /// adapt to this experiment's changes.
    #[arg(long, value_name = "RESULTS_DIR")]
    from: Option<PathBuf>,
    #[command(flatten)]
    common: Common,
}

/// Where a run begins.
pub(crate) enum Begin {
    /// From the initial state.
    Fresh,
    /// From a checkpoint of this run.
    Resume(Box<experiment::CheckedCheckpoint>),
    /// From another run's trained learner.
    State(Box<experiment::LearnerState>),
    /// From the start again, as a run killed before its first checkpoint began.
    Restart(Box<start::StartRecord>),
}

mod resume;
mod start;
pub use resume::Resume;
use start::save_checkpoint;

/// Options shared by `run` and `resume`.
#[derive(Debug, clap::Args)]
struct Common {
    /// Write no figures.
    #[arg(long)]
    no_figures: bool,
    /// The figures also rasterised to PNG besides their SVG: `all` (the default), `none`, or
    /// names separated by commas (fig12_5, fig12_6, fig12_7, fig12_9, fig12_10, adaptation, postures);
    /// rasterising is most of the figures' time
    #[arg(long, value_name = "FIGURES", conflicts_with = "no_figures", value_parser = crate::figures::Png::parse)]
    png: Option<crate::figures::Png>,
    /// Threads for the run: training on one, the tests (and the special-end agreement) beside
    /// it on the others (default: the cores, at most 8); results are the same for any number.
    #[arg(long)]
    threads: Option<usize>,
    /// Save a checkpoint (checkpoint.json) after every this many training steps.
    #[arg(long, value_name = "N")]
    checkpoint_every: Option<usize>,
    /// Stop as Ctrl-C would after this training step (for tests of resuming).
    #[arg(long, hide = true, value_name = "STEP")]
    stop_at_step: Option<usize>,
    /// Stop as Ctrl-C would when training is done and a later phase begins (for tests).
    #[arg(long, hide = true)]
    stop_at_phase: bool,
}

impl Run {
    pub fn run(&self) -> Result<(), Failure> {
        // Parsed, changed by the options, then checked once: errors name `path:line:col`
        // (syntax, unknown fields, wrong types) or `path: field: message` (the check).
        let mut config = crate::report::read::read_config(&self.config)?;
        if let Some(seed) = self.seed {
            config.seed = seed;
        }
        if let Some(steps) = self.steps {
            if steps == 0 {
                return Err(Failure::Input("--steps: must be at least 1".into()));
            }
            config.steps = steps;
            config.figures.snapshots.retain(|&s| s <= steps);
        }
        let budget =
            Budget::new("--time-budget", self.time_budget).map_err(|e| Failure::Input(e.to_string()))?;
        let experiment = config.check_within(budget).map_err(|e| match self.steps {
            Some(steps) if e.path == "steps" => Failure::Input(format!("--steps: {steps}: {}", e.message)),
            _ => Failure::Input(LoadError::checked(&self.config, e).to_string()),
        })?;
        let config = experiment.config();
        let out = self
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from(format!("results/{}-seed{}", config.name, config.seed)));
        let begin = match &self.from {
            None => Begin::Fresh,
            Some(dir) => {
                let saved = crate::analyse::load(dir)?;
                if saved.format_version != experiment::SAVED_LEARNER_VERSION {
                    return Err(Failure::Input(format!(
                        "--from {}: format_version {} is not the supported {}",
                        dir.display(),
                        saved.format_version,
                        experiment::SAVED_LEARNER_VERSION
                    )));
                }
                if saved.config.network != config.network || saved.config.task != config.task {
                    return Err(Failure::Input(format!(
                        "--from {}: its learner has another task or network than {}",
                        dir.display(),
                        self.config.display()
                    )));
                }
                if saved.learner.step > config.steps {
                    return Err(Failure::Input(format!(
                        "--from {}: its learner has taken {} steps, past this run's {}",
                        dir.display(),
                        saved.learner.step,
                        config.steps
                    )));
                }
                Begin::State(Box::new(saved.learner))
            }
        };
        let from_step = if let Begin::State(state) = &begin { state.step } else { 0 };
        self.common.check(&experiment, None, from_step, budget)?;
        // The same experiment and seed run again replace their own results; anything else in
        // the folder needs --force.
        let force = self.force || crate::files::replaceable(&out, &config.name, config.seed)?;
        let claim = Claim::new(&out, ClaimMode::New { force })?;
        self.common.execute(claim, &out, &experiment, begin, self.time_budget)
    }
}

/// Threads a run uses unless told: the cores, at most 8 (a test of chapter 12 is four chunks of
/// 250 trials, and training keeps one thread busy).
fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get()).min(8)
}

impl Common {
    /// The options given, else those the run was started with (`resumed`), bounded.
    fn options(&self, resumed: Option<&StoredOptions>) -> Result<RunOptions, Failure> {
        let threads = self.threads.or(resumed.map(|o| o.threads)).unwrap_or_else(default_threads);
        check_threads("--threads", threads).map_err(|e| Failure::Input(e.to_string()))?;
        if self.checkpoint_every == Some(0) {
            return Err(Failure::Input("--checkpoint-every: must be at least 1".into()));
        }
        let checkpoint_every = self.checkpoint_every.or(resumed.and_then(|o| o.checkpoint_every));
        Ok(RunOptions { threads, checkpoint_every })
    }

    /// Checks the options before the folder is claimed: bounded, checkpoints within `budget`.
    fn check(
        &self,
        experiment: &Experiment,
        resumed: Option<&StoredOptions>,
        from_step: usize,
        budget: Budget,
    ) -> Result<(), Failure> {
        let Some(every) = self.options(resumed)?.checkpoint_every else { return Ok(()) };
        let field = if self.checkpoint_every.is_some() { "--checkpoint-every" } else { STORED_EVERY };
        check_checkpoints(field, experiment.config(), every, from_step, budget)
            .map_err(|e| Failure::Input(e.to_string()))
    }

    /// Runs (or resumes) into `out`: checkpoints as asked, a checkpoint and exit code 130 on
    /// Ctrl-C, the results at the end (and the checkpoint removed).
    fn execute(
        &self,
        mut claim: Claim,
        out: &Path,
        experiment: &Experiment,
        from: Begin,
        time_budget: f64,
    ) -> Result<(), Failure> {
        let config = experiment.config();
        // A resumed run goes on with the options it was started with, unless given again.
        let resumed = match &from {
            Begin::Resume(c) => c.checkpoint().options.clone(),
            Begin::Restart(r) => Some(r.options.clone()),
            _ => None,
        };
        let resumed = resumed.as_ref();
        let options = self.options(resumed)?;
        let no_figures = self.no_figures || resumed.is_some_and(|o| o.no_figures);
        let png = match &self.png {
            Some(png) => png.clone(),
            None => crate::figures::Png::from_names(resumed.and_then(|o| o.png.as_deref()))
                .map_err(|e| Failure::Input(format!("checkpoint: options.png: {e}")))?,
        };
        // The wall time of the parts before this one (a resumed run), carried by checkpoints.
        let earlier = resumed.map_or(0.0, |o| o.elapsed_s);
        let start = Instant::now();
        let stored = |start: Instant| StoredOptions {
            threads: options.threads,
            checkpoint_every: options.checkpoint_every,
            no_figures,
            png: png.names(),
            time_budget,
            elapsed_s: earlier + start.elapsed().as_secs_f64(),
        };
        // What the run starts with, for `resume` to start it again if it dies before its first
        // checkpoint (a small file: the config and the options, and a `--from` state).
        if let Begin::Fresh | Begin::State(_) = &from {
            let state = if let Begin::State(s) = &from { Some((**s).clone()) } else { None };
            start::StartRecord::new(config.clone(), stored(start), state).write(out)?;
        }
        // SIGINT (Ctrl-C) and SIGTERM each raise a flag of their own; the run stops at the next
        // step with a checkpoint and exits with 128 plus the signal's number.
        let (sigint, sigterm) = (Arc::new(AtomicBool::new(false)), Arc::new(AtomicBool::new(false)));
        // A second signal while the first is being honoured ends the process at once.
        for (signal, flag) in
            [(signal_hook::consts::SIGINT, &sigint), (signal_hook::consts::SIGTERM, &sigterm)]
        {
            let failed = |e: std::io::Error| Failure::Other(format!("signal handler: {e}"));
            signal_hook::flag::register_conditional_shutdown(signal, 128 + signal, Arc::clone(flag))
                .map_err(failed)?;
            signal_hook::flag::register(signal, Arc::clone(flag)).map_err(failed)?;
        }
        let interrupted = || sigint.load(Ordering::SeqCst) || sigterm.load(Ordering::SeqCst);
        let signal = || {
            if sigterm.load(Ordering::SeqCst) {
                signal_hook::consts::SIGTERM
            } else {
                signal_hook::consts::SIGINT
            }
        };
        let mut progress = crate::progress::Progress::new();
        let mut write_error = None;
        // A folder that holds a checkpoint is kept whatever happens next.
        let kept_checkpoint = std::cell::Cell::new(false);
        let mut observer = |event: Event<'_>| match event {
            Event::Step(step, steps) => {
                progress.update("training and tests", step, steps);
                if interrupted() || self.stop_at_step == Some(step) {
                    Control::Stop
                } else {
                    Control::Continue
                }
            }
            Event::Checkpoint(cp) => {
                kept_checkpoint.set(true);
                if let Err(e) = save_checkpoint(out, cp, stored(start)) {
                    write_error = Some(e);
                    return Control::Stop;
                }
                Control::Continue
            }
            Event::Evaluated(_) => Control::Continue,
            Event::Phase(phase, done, total) => {
                progress.update(phase, done, total);
                if interrupted() || self.stop_at_phase { Control::Stop } else { Control::Continue }
            }
        };
        let outcome = match from {
            Begin::Fresh => experiment::run_with_options(experiment, &options, &mut observer),
            Begin::Resume(cp) => experiment::resume(*cp, &options, &mut observer),
            Begin::State(state) => experiment::run_from_state(experiment, *state, &options, &mut observer),
            Begin::Restart(record) => match record.from {
                None => experiment::run_with_options(experiment, &options, &mut observer),
                Some(state) => experiment::run_from_state(experiment, state, &options, &mut observer),
            },
        };
        if kept_checkpoint.get() {
            claim.keep();
        }
        if outcome.is_err() {
            // A run that failed is not started again by `resume`.
            let _ = start::remove(out);
        }
        let outcome = outcome.map_err(|e| match e {
            RunError::Options(_) | RunError::State(_) => Failure::Input(e.to_string()),
            _ => Failure::Other(e.to_string()),
        })?;
        if let Some(e) = write_error {
            return Err(e);
        }
        let wall = crate::outputs::WallTime { this_part: start.elapsed().as_secs_f64(), earlier };
        match outcome {
            Outcome::Stopped(cp) => {
                save_checkpoint(out, &cp, stored(start))?;
                claim.keep();
                progress.end_line();
                eprintln!(
                    "stopped after step {} of {}; checkpoint in {}; continue with: cargo xtask resume {}",
                    cp.learner.step,
                    cp.config.steps,
                    out.join(CHECKPOINT_FILE).display(),
                    out.display()
                );
                Err(Failure::Interrupted(signal()))
            }
            Outcome::Finished(report) => {
                claim.keep();
                // The results files are written while the figures are drawn.
                let results =
                    || crate::outputs::write_results(out, experiment, &report, wall, options.threads);
                // Interrupted after the last phase began: the results are complete and kept, the
                // figures left out, and the exit code says so.
                let late_signal = interrupted();
                let (written, drawn) = std::thread::scope(|s| {
                    let written = s.spawn(results);
                    let drawn = if !no_figures && !late_signal {
                        crate::figures::write_all(
                            out,
                            experiment,
                            &report,
                            &png,
                            &mut progress,
                            options.threads,
                        )
                    } else {
                        Ok(())
                    };
                    (
                        written
                            .join()
                            .unwrap_or_else(|_| Err(Failure::Other("writing the results failed".into()))),
                        drawn,
                    )
                });
                written?;
                drawn?;
                if !late_signal {
                    let page = crate::report::render(&[out.to_owned()])?;
                    write_atomic(&out.join(crate::report::REPORT_FILE), page.as_bytes())?;
                }
                let cp = out.join(CHECKPOINT_FILE);
                if cp.exists() {
                    std::fs::remove_file(&cp)
                        .map_err(|e| Failure::Other(format!("{}: {e}", cp.display())))?;
                }
                start::remove(out)?;
                progress.end_line();
                // The results on stdout, everything else on stderr.
                for g in &report.grasps {
                    let st = &g.stats;
                    println!(
                        "grasps ({:?}): success {:.1} %, collisions: transit {:.1} %, pre-grasp {:.1} %, approach {:.1} %; from below {:.1} %",
                        st.approach,
                        100.0 * st.success_rate,
                        100.0 * st.transit_collision_rate,
                        100.0 * st.pregrasp_collision_rate,
                        100.0 * st.approach_collision_rate,
                        100.0 * st.from_below_share
                    );
                }
                let last = report.last();
                println!(
                    "{}: step {}: position error {:.5} m ({:.3} % of {}), orientation error {}; {:.2} s; results in {}",
                    config.name,
                    last.step,
                    last.position_m,
                    last.position_pct,
                    config.task.position_scale(),
                    last.orientation_deg.map_or("n/a".to_owned(), |o| format!("{o:.3} deg")),
                    wall.total(),
                    out.display()
                );
                if late_signal {
                    eprintln!(
                        "interrupted after the run's last phase began: results written, figures left out"
                    );
                    return Err(Failure::Interrupted(signal()));
                }
                Ok(())
            }
        }
    }
}
