//! Checkpoints: the whole state of a run between two training steps (network, outputs, random
//! generator, step, tests and snapshots so far), in a versioned serde format, from which a run
//! continues exactly as if it had never stopped.

use local_linear_map::{ConfigError, LearnerState};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Evaluation, Experiment, ExperimentConfig, Snapshot};

/// The checkpoint format this crate writes and reads.
pub const CHECKPOINT_VERSION: u32 = 1;

/// The exact position of a ChaCha8 generator: seed, stream and word position.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RngState {
    /// The 256-bit seed.
    pub seed: [u8; 32],
    /// The stream.
    pub stream: u64,
    /// The position in the stream, in 32-bit words: high and low 64 bits.
    pub word_pos: [u64; 2],
}

impl RngState {
    /// Where `rng` stands.
    #[must_use]
    pub fn capture(rng: &ChaCha8Rng) -> Self {
        let pos = rng.get_word_pos();
        Self { seed: rng.get_seed(), stream: rng.get_stream(), word_pos: [(pos >> 64) as u64, pos as u64] }
    }

    /// A generator standing exactly there.
    #[must_use]
    pub fn restore(&self) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::from_seed(self.seed);
        rng.set_stream(self.stream);
        rng.set_word_pos((u128::from(self.word_pos[0]) << 64) | u128::from(self.word_pos[1]));
        rng
    }
}

/// A run stopped between two training steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// Must equal [`CHECKPOINT_VERSION`] to resume.
    pub format_version: u32,
    /// The experiment (with any seed or step overrides applied).
    pub config: ExperimentConfig,
    /// The learner.
    pub learner: LearnerState,
    /// The training generator.
    pub rng: RngState,
    /// The tests so far.
    pub evaluations: Vec<Evaluation>,
    /// The snapshots so far.
    pub snapshots: Vec<Snapshot>,
    /// Training cylinders skipped so far.
    pub skipped_steps: usize,
    /// Of which in a row just before the checkpoint.
    pub unseen_in_a_row: usize,
}

/// A checkpoint whose version and config have been checked: what [`crate::resume`] takes.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckedCheckpoint {
    pub(crate) experiment: Experiment,
    pub(crate) checkpoint: Checkpoint,
}

impl CheckedCheckpoint {
    /// The checked experiment of the stopped run.
    #[must_use]
    pub fn experiment(&self) -> &Experiment {
        &self.experiment
    }

    /// The checkpoint.
    #[must_use]
    pub fn checkpoint(&self) -> &Checkpoint {
        &self.checkpoint
    }
}

impl Checkpoint {
    /// Checks the version and the config (the learned state is checked against the config
    /// when the run resumes).
    ///
    /// # Errors
    /// A [`ConfigError`] naming the problem (config fields under `config.`).
    pub fn check(self) -> Result<CheckedCheckpoint, ConfigError> {
        if self.format_version != CHECKPOINT_VERSION {
            return Err(ConfigError::new(
                "format_version",
                format!(
                    "{} is not the supported checkpoint version {CHECKPOINT_VERSION}",
                    self.format_version
                ),
            ));
        }
        let experiment = self.config.clone().check().map_err(|e| e.under("config"))?;
        Ok(CheckedCheckpoint { experiment, checkpoint: self })
    }
}
