//! `cargo xtask resume DIR`: a stopped run continued from its checkpoint, with the options it
//! was started with unless given others.

use std::path::PathBuf;

use experiment::Checkpoint;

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
        // A run that finished has nothing to resume: said, and not an error.
        if !path.exists() && self.dir.join("summary.json").is_file() {
            println!(
                "{}: the run is finished (summary.json, no checkpoint): nothing to resume",
                self.dir.display()
            );
            return Ok(());
        }
        let text =
            std::fs::read_to_string(&path).map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
        let checkpoint: Checkpoint = serde_json::from_str(&text)
            .map_err(|e| Failure::Input(format!("{}:{}:{}: {e}", path.display(), e.line(), e.column())))?;
        let checked = checkpoint.check().map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
        let experiment = checked.experiment().clone();
        let claim = Claim::new(&self.dir, ClaimMode::Resume)?;
        let budget =
            checked.checkpoint().options.as_ref().map_or(experiment::limits::MAX_SECONDS, |o| o.time_budget);
        self.common.execute(claim, &self.dir, &experiment, Begin::Resume(Box::new(checked)), budget)
    }
}
