//! What a run writes so that it can be resumed: its checkpoints (with the metrics so far), and
//! its start record, `start.json`: written as soon as the run holds its folder (before
//! any calibration or training), removed with the checkpoint when the run is done. A run killed
//! before its first checkpoint (`kill -9`, the OOM killer, a power cut) leaves it, and
//! `cargo xtask resume` then runs the experiment again from its start, to the same results.
//! It holds the checked experiment as the run took it (the file's, with the command line's
//! overrides), the run's options, and the learned state of `--from`; a checksum seals it.

use std::path::Path;

use experiment::{Checkpoint, ExperimentConfig, LearnerState, RunReport, StoredOptions, fnv1a};
use serde::{Deserialize, Serialize};

use crate::Failure;
use crate::files::write_atomic;

/// Name of the start record in a results folder.
pub const START_FILE: &str = "start.json";

/// Version of the start record's format.
const START_VERSION: u32 = 1;

/// What a run started with.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartRecord {
    /// [`START_VERSION`].
    pub format_version: u32,
    /// The experiment, overrides applied, as checked.
    pub config: ExperimentConfig,
    /// The run's options (the wall time so far: none).
    pub options: StoredOptions,
    /// The learned state the run started from (`--from`), if any.
    pub from: Option<LearnerState>,
    /// FNV-1a of the record's JSON with this field empty.
    pub checksum: String,
}

impl StartRecord {
    /// A sealed record.
    pub fn new(config: ExperimentConfig, options: StoredOptions, from: Option<LearnerState>) -> Self {
        let mut record =
            Self { format_version: START_VERSION, config, options, from, checksum: String::new() };
        record.checksum = record.compute_checksum();
        record
    }

    fn compute_checksum(&self) -> String {
        let unsealed = Self { checksum: String::new(), ..self.clone() };
        fnv1a(serde_json::to_string(&unsealed).unwrap_or_default().as_bytes())
    }

    /// Writes the record into `out` atomically.
    pub fn write(&self, out: &Path) -> Result<(), Failure> {
        let text = serde_json::to_string(self).map_err(|e| Failure::Other(format!("start record: {e}")))?;
        write_atomic(&out.join(START_FILE), text.as_bytes())
    }

    /// The record in `dir`, if it has one: read within bounds, its version and seal checked
    /// (the config itself is checked by the caller, within the record's time budget).
    ///
    /// # Errors
    /// [`Failure::Input`] naming the file if it cannot be read or parsed, or is of another
    /// version, or was edited or damaged.
    pub fn read(dir: &Path) -> Result<Option<Self>, Failure> {
        let path = dir.join(START_FILE);
        if !path.exists() {
            return Ok(None);
        }
        let text = crate::report::read_at_most(&path, experiment::limits::MAX_STATE_FILE_BYTES)?;
        let record: Self = serde_json::from_str(&text)
            .map_err(|e| Failure::Input(format!("{}:{}:{}: {e}", path.display(), e.line(), e.column())))?;
        if record.format_version != START_VERSION {
            return Err(Failure::Input(format!(
                "{}: format_version {} is not the supported {START_VERSION}",
                path.display(),
                record.format_version
            )));
        }
        if record.checksum != record.compute_checksum() {
            return Err(Failure::Input(format!(
                "{}: checksum: does not match the record: it was edited or damaged",
                path.display()
            )));
        }
        Ok(Some(record))
    }
}

/// Removes the start record of a finished run.
pub fn remove(out: &Path) -> Result<(), Failure> {
    let path = out.join(START_FILE);
    match std::fs::remove_file(&path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(Failure::Other(format!("{}: {e}", path.display()))),
    }
}

/// Writes the checkpoint, sealed and with the run's options, and the metrics so far, each
/// atomically.
pub fn save_checkpoint(out: &Path, cp: &Checkpoint, options: StoredOptions) -> Result<(), Failure> {
    let sealed = Checkpoint { options: Some(options), ..cp.clone() }.sealed();
    let text = serde_json::to_string(&sealed).map_err(|e| Failure::Other(format!("checkpoint: {e}")))?;
    write_atomic(&out.join(super::CHECKPOINT_FILE), text.as_bytes())?;
    let partial = RunReport {
        evaluations: cp.evaluations.clone(),
        snapshots: Vec::new(),
        skipped_steps: cp.skipped_steps,
        grasps: Vec::new(),
        learner: None,
        special_end: None,
        restarts: Vec::new(),
    };
    write_atomic(&out.join("metrics.csv"), experiment::metrics_csv(&partial).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_start_record_reads_back_and_an_edited_one_is_refused() {
        let dir = std::env::temp_dir().join(format!("visuomotor-start-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        assert!(StartRecord::read(&dir).unwrap().is_none(), "no record: nothing to start again");
        let options = StoredOptions {
            threads: 2,
            checkpoint_every: None,
            no_figures: true,
            png: None,
            time_budget: 60.0,
            elapsed_s: 0.0,
        };
        let record = StartRecord::new(ExperimentConfig::chapter12(), options, None);
        record.write(&dir).unwrap();
        let back = StartRecord::read(&dir).unwrap().expect("a record");
        assert_eq!(back.config, record.config);
        assert_eq!(back.checksum, record.checksum);
        // Another seed written into the file by hand: refused, naming the file.
        let path = dir.join(START_FILE);
        let text = std::fs::read_to_string(&path).unwrap();
        let edited = text.replacen("\"seed\":1,", "\"seed\":2,", 1);
        assert_ne!(edited, text);
        std::fs::write(&path, edited).unwrap();
        let Err(Failure::Input(e)) = StartRecord::read(&dir) else { panic!("an edited record was read") };
        assert!(e.contains("start.json") && e.contains("edited or damaged"), "{e}");
        remove(&dir).unwrap();
        assert!(!path.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
