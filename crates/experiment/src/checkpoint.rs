//! Checkpoints: the whole state of a run between two training steps (network, outputs, random
//! generator, step, tests and snapshots so far), in a versioned serde format, from which a run
//! continues exactly as if it had never stopped.

use local_linear_map::{ConfigError, LearnerState};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Evaluation, Experiment, ExperimentConfig, Snapshot};

/// The checkpoint format this crate writes and reads (2: sealed, with the run's options; 3: the
/// options of the special-end rule, the neighbour targets, the reported corrections and the
/// grasp approach in the config; 4: the wall time of the run so far in its options).
pub const CHECKPOINT_VERSION: u32 = 4;

/// 64-bit FNV-1a of `bytes`, as 16 hex digits: a checksum against damage and edits.
#[must_use]
pub fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The options a run was started with, kept in its checkpoints so that a resumed run goes on
/// with them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StoredOptions {
    /// Threads for the tests.
    pub threads: usize,
    /// Checkpoints every this many steps.
    pub checkpoint_every: Option<usize>,
    /// Whether the figures are left out.
    pub no_figures: bool,
    /// The figures also rasterised to PNG, by name, if not all of them (`--png`; every figure
    /// is written as SVG). Left out of the text when all are, as in checkpoints made before
    /// there was a choice.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub png: Option<Vec<String>>,
    /// The time budget the run was checked within, in estimated seconds.
    pub time_budget: f64,
    /// Seconds of wall time the run had taken when the checkpoint was written (all its parts),
    /// so that a resumed run reports the time of the whole.
    #[serde(default)]
    pub elapsed_s: f64,
}

/// What makes a checkpoint tamper-evident: the hash of its config and the checksum of all its
/// content (both FNV-1a over the content's RON text, the seal left out).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Seal {
    /// Hash of the config.
    pub config_hash: String,
    /// Checksum of the whole checkpoint.
    pub checksum: String,
}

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
    /// The remedy's averages of the error signal, `(short, long)`, if the run has a remedy.
    #[serde(default)]
    pub detector: Option<(f64, f64)>,
    /// Steps at which the remedy restarted the schedules.
    #[serde(default)]
    pub restarts: Vec<usize>,
    /// The special-end rule learned from training's moves so far, for a run that learns it so.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observed_end: Option<crate::special_end::ObservedEnd>,
    /// The options the run was started with (set by the caller that writes the checkpoint).
    #[serde(default)]
    pub options: Option<StoredOptions>,
    /// The seal, made by [`Checkpoint::sealed`] and verified by [`Checkpoint::check`].
    #[serde(default)]
    pub seal: Option<Seal>,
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
    /// The seal of this checkpoint's content as it stands.
    fn compute_seal(&self) -> Seal {
        let unsealed = Self { seal: None, ..self.clone() };
        Seal {
            config_hash: fnv1a(ron_text(&self.config).as_bytes()),
            checksum: fnv1a(ron_text(&unsealed).as_bytes()),
        }
    }

    /// The checkpoint with its seal set (for writing).
    #[must_use]
    pub fn sealed(mut self) -> Self {
        self.seal = None;
        self.seal = Some(self.compute_seal());
        self
    }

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
        let Some(seal) = &self.seal else {
            return Err(ConfigError::new("seal", "missing: the checkpoint was not written by a run"));
        };
        let expected = self.compute_seal();
        if seal.config_hash != expected.config_hash {
            return Err(ConfigError::new(
                "config",
                format!(
                    "does not match the checkpoint's config hash ({} against {}): the checkpoint was edited or damaged",
                    expected.config_hash, seal.config_hash
                ),
            ));
        }
        if seal.checksum != expected.checksum {
            return Err(ConfigError::new(
                "seal.checksum",
                format!(
                    "{} does not match the content ({}): the checkpoint was edited or damaged",
                    seal.checksum, expected.checksum
                ),
            ));
        }
        // The run was checked within its own budget (kept in the sealed options).
        let budget = self.options.as_ref().map_or_else(crate::limits::Budget::default, |o| {
            crate::limits::Budget { seconds: o.time_budget }
        });
        let experiment = self.config.clone().check_within(budget).map_err(|e| e.under("config"))?;
        Ok(CheckedCheckpoint { experiment, checkpoint: self })
    }
}

/// RON text of a value (for the seal: RON prints every `f64` so that it reads back to the same
/// value, so a checkpoint read from JSON prints the same text again).
fn ron_text<T: Serialize>(value: &T) -> String {
    ron::to_string(value).unwrap_or_default()
}
