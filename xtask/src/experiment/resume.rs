//! `cargo xtask resume DIR`: a stopped run continued from its checkpoint, with the options it
//! was started with unless given others.

use std::path::PathBuf;

use experiment::limits::{Budget, check_threads};
use experiment::{Checkpoint, ConfigError, StoredOptions};

use super::start::{START_FILE, StartRecord};
use super::{Begin, CHECKPOINT_FILE, Common};
use crate::Failure;
use crate::files::{Claim, ClaimMode};

/// `cargo xtask resume DIR`: continue a run from its checkpoint.
#[derive(Debug, clap::Args)]
pub struct Resume {
    /// The results folder holding `checkpoint.json`.
    dir: PathBuf,
    #[command(flatten)]
    common: Common,
}

impl Resume {
    pub fn run(&self) -> Result<(), Failure> {
        let path = self.dir.join(CHECKPOINT_FILE);
        // A run killed before its first checkpoint starts again from its start record.
        let record = if path.exists() { None } else { StartRecord::read(&self.dir)? };
        if let Some(record) = record {
            return self.restart(record);
        }
        if !path.exists() && self.dir.is_dir() && crate::files::holds_nothing(&self.dir) {
            return Err(Failure::Input(format!(
                "{}: the run was killed before it recorded its start (the folder holds nothing of it): nothing to resume; run it again (the folder is taken without --force)",
                self.dir.display()
            )));
        }
        // A run that finished has nothing to resume: said, and not an error.
        if !path.exists() && self.dir.join("summary.json").is_file() {
            println!(
                "{}: the run is finished (summary.json, no checkpoint): nothing to resume",
                self.dir.display()
            );
            return Ok(());
        }
        // No checkpoint a checked experiment writes is larger: a larger one is not read.
        let text = crate::report::read_at_most(&path, experiment::limits::MAX_STATE_FILE_BYTES)?;
        let checkpoint: Checkpoint = serde_json::from_str(&text)
            .map_err(|e| Failure::Input(format!("{}:{}:{}: {e}", path.display(), e.line(), e.column())))?;
        drop(text);
        let in_file = |e: ConfigError| Failure::Input(format!("{}: {e}", path.display()));
        // The options it keeps, the budget among them, are bounded as the command line's are
        // before the config is checked within that budget, as a config file's is.
        let budget = match &checkpoint.options {
            Some(o) => check_stored(o).map_err(in_file)?,
            None => Budget::default(),
        };
        let checked = checkpoint.check().map_err(in_file)?;
        let stored = checked.checkpoint().options.clone();
        self.common.check(
            checked.experiment(),
            stored.as_ref(),
            checked.checkpoint().learner.step,
            budget,
        )?;
        let experiment = checked.experiment().clone();
        let claim = Claim::new(&self.dir, ClaimMode::Resume)?;
        self.common.execute(claim, &self.dir, &experiment, Begin::Resume(Box::new(checked)), budget.seconds)
    }
}

impl Resume {
    /// Runs again from the start what `record` says a run killed before its first checkpoint
    /// began, with its options unless given others: the same results as if it had never died.
    fn restart(&self, record: StartRecord) -> Result<(), Failure> {
        let path = self.dir.join(START_FILE);
        let in_file = |e: ConfigError| Failure::Input(format!("{}: {e}", path.display()));
        let budget = check_stored(&record.options).map_err(in_file)?;
        let experiment =
            record.config.clone().check_within(budget).map_err(|e| in_file(e.under("config")))?;
        let from_step = record.from.as_ref().map_or(0, |s| s.step);
        self.common.check(&experiment, Some(&record.options), from_step, budget)?;
        let claim = Claim::new(&self.dir, ClaimMode::Resume)?;
        eprintln!(
            "{}: killed before its first checkpoint: running it again from its start",
            self.dir.display()
        );
        self.common.execute(claim, &self.dir, &experiment, Begin::Restart(Box::new(record)), budget.seconds)
    }
}

/// Checks the options a checkpoint keeps as the command line's are checked (a checkpoint may
/// have been edited by hand): the threads, the checkpoints' interval, the time budget (returned)
/// and the wall time so far.
///
/// # Errors
/// At the field under `options`.
fn check_stored(options: &StoredOptions) -> Result<Budget, ConfigError> {
    check_threads("options.threads", options.threads)?;
    if options.checkpoint_every == Some(0) {
        return Err(ConfigError::new("options.checkpoint_every", "must be at least 1"));
    }
    if !(options.elapsed_s.is_finite() && options.elapsed_s >= 0.0) {
        return Err(ConfigError::new(
            "options.elapsed_s",
            format!("{} must be finite and not negative", options.elapsed_s),
        ));
    }
    Budget::new("options.time_budget", options.time_budget)
}

#[cfg(test)]
mod tests {
    use experiment::{Control, Event, ExperimentConfig, Outcome, RunOptions};

    use super::*;

    /// A checkpoint of chapter 12 shortened to 200 steps, stopped after its first step.
    fn stopped() -> Checkpoint {
        let mut config = ExperimentConfig::chapter12();
        config.steps = 200;
        config.figures.snapshots = vec![0];
        let experiment = config.check().expect("checks");
        let options = RunOptions { threads: 1, checkpoint_every: None };
        let stop = &mut |e: Event<'_>| match e {
            Event::Step(..) => Control::Stop,
            _ => Control::Continue,
        };
        match experiment::run_with_options(&experiment, &options, stop).expect("runs") {
            Outcome::Stopped(cp) => *cp,
            Outcome::Finished(_) => unreachable!("stopped after the first step"),
        }
    }

    #[test]
    fn a_checkpoint_edited_and_sealed_again_is_checked_within_a_bounded_budget() {
        let dir = std::env::temp_dir().join(format!("visuomotor-resume-sealed-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let cp = stopped();
        let options = StoredOptions {
            threads: 1,
            checkpoint_every: None,
            no_figures: true,
            png: None,
            time_budget: 60.0,
            elapsed_s: 0.0,
        };
        let resume = |cp: Checkpoint| {
            let text = serde_json::to_string(&cp.sealed()).unwrap();
            std::fs::write(dir.join(CHECKPOINT_FILE), &text).unwrap();
            let common = Common {
                no_figures: true,
                png: None,
                threads: None,
                checkpoint_every: None,
                stop_at_step: None,
                stop_at_phase: false,
            };
            let result = Resume { dir: dir.clone(), common }.run();
            let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
            assert_eq!(names, [CHECKPOINT_FILE], "nothing written");
            assert_eq!(std::fs::read_to_string(dir.join(CHECKPOINT_FILE)).unwrap(), text);
            match result {
                Err(Failure::Input(m)) => m,
                other => panic!("not refused: {other:?}"),
            }
        };
        // A budget past the limit, sealed as a run would seal it.
        let huge = StoredOptions { time_budget: 1e300, ..options.clone() };
        let m = resume(Checkpoint { options: Some(huge), ..cp.clone() });
        assert!(m.contains("checkpoint.json: options.time_budget: 1.000e300 is more than the limit"), "{m}");
        // A config whose steps the budget cannot hold.
        let mut long = Checkpoint { options: Some(options.clone()), ..cp.clone() };
        long.config.steps = 100_000_000;
        let m = resume(long);
        assert!(m.contains("checkpoint.json: config.steps: the experiment is estimated to take"), "{m}");
        // As many threads as a million.
        let threads = StoredOptions { threads: 1_000_000, ..options };
        let m = resume(Checkpoint { options: Some(threads), ..cp });
        assert!(m.contains("checkpoint.json: options.threads: 1000000 is more than the limit of 256"), "{m}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
