//! The experiment file: every number of the world, the network, the learner, the schedule and
//! the evaluation. Parsed from RON with unknown fields rejected, then checked by
//! [`ExperimentConfig::validate`].

use std::fmt;
use std::ops::Range;

use nested_som::{HierarchySpec, LevelSpec, Schedule};
use serde::{Deserialize, Serialize};

use crate::WorldConfig;

/// Which arm learns, and so the signal and joint dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Task {
    /// Chapter 11: the arm without gripper puts its wrist on the cylinder's centre. 4-D
    /// signals (images of a point), 3 joints.
    Wrist,
    /// Chapter 12: the arm with gripper puts its gripper centre on the cylinder's centre and its
    /// normal along the axis. 8-D signals, 5 joints.
    Gripper,
}

impl Task {
    /// Dimension of the signals.
    #[must_use]
    pub const fn input_dim(self) -> usize {
        match self {
            Self::Wrist => 4,
            Self::Gripper => 8,
        }
    }

    /// Number of joints.
    #[must_use]
    pub const fn joints(self) -> usize {
        match self {
            Self::Wrist => 3,
            Self::Gripper => 5,
        }
    }
}

/// How a level's weights start.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum LevelInit {
    /// Each node at the level's slice of the signal of a random cylinder (for the position
    /// levels: the images of a random workspace point).
    Samples,
    /// Each component uniform in `[low, high)`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
}

/// One level of the network.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelConfig {
    /// Lattice shape.
    pub shape: Vec<usize>,
    /// Slice of the signal the level sees.
    pub input: Range<usize>,
    /// Learning rate of the weights.
    pub rate: Schedule,
    /// Neighbourhood width for the weights.
    pub width: Schedule,
    /// Neighbourhood width for the outputs.
    pub output_width: Schedule,
    /// Initial weights.
    pub init: LevelInit,
}

/// The network: levels top first, and the neighbourhood cut-off (0: exact).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkConfig {
    /// Levels, top (coarsest) first.
    pub levels: Vec<LevelConfig>,
    /// Neighbourhood weights below this are skipped; 0 is exact.
    pub cutoff: f64,
}

impl NetworkConfig {
    /// The nested map's description for signals of dimension `input_dim`.
    #[must_use]
    pub fn hierarchy(&self, input_dim: usize) -> HierarchySpec {
        HierarchySpec {
            input_dim,
            levels: self
                .levels
                .iter()
                .map(|l| LevelSpec {
                    shape: l.shape.clone(),
                    input: l.input.clone(),
                    rate: l.rate,
                    width: l.width,
                    output_width: l.output_width,
                })
                .collect(),
        }
    }
}

/// Which movements a training step makes and learns from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Training {
    /// Section 12.5: gross move, one corrective move (12.9) on the controlled point, learning
    /// by (12.10).
    Reach,
    /// Section 12.7: gross move with the slid-out point, then the first approach move
    /// `dphi = gain A (u~ - v~'_i)` with `v~'_i` the signal of the gripper centre; learning by
    /// (12.13) and the rank-one form of (12.15). The seed's `gain` is `gamma_1 = 0.5`.
    Approach {
        /// Step size of the first approach move.
        gain: f64,
    },
}

/// The grasp strategy of section 12.7 and its tests.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspConfig {
    /// Posture every grasp starts from (the arm raised above the workspace).
    pub rest_posture: Vec<f64>,
    /// Approach move `n` (from 1) has step size `gain_base + gain_step n`, capped at
    /// `gain_max`; the seed's 0.3 + 0.2 n.
    pub gain_base: f64,
    /// See `gain_base`.
    pub gain_step: f64,
    /// See `gain_base`.
    pub gain_max: f64,
    /// Most approach moves (the seed makes 3).
    pub max_moves: usize,
    /// The approach stops early once `|u~ - v~'|` (target signal against the gripper centre's)
    /// falls below this; 0 never stops early.
    pub tolerance: f64,
    /// Largest orientation error of a successful grasp, in degrees.
    pub success_angle_deg: f64,
    /// Paths are checked at postures between which no point of the arm moves farther than this
    /// (metres).
    pub path_resolution: f64,
    /// Also train a network on the gripper centre (no slid-out point, reaching) and test the
    /// direct approach with it (gross move plus plain corrections) for comparison.
    pub compare_direct: bool,
}

/// The output layer and the movements of a training step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerConfig {
    /// Learning rate `eps'` of the outputs (12.11).
    pub output_rate: Schedule,
    /// `delta1` of (12.10).
    pub delta1: f64,
    /// The matrices are not learned when `|dv|^2` falls below this.
    pub min_dv_norm2: f64,
    /// Posture all outputs `phi` start near, one angle per joint.
    pub initial_posture: Vec<f64>,
    /// Standard deviation of the Gaussian noise added to each initial output angle.
    pub posture_noise: f64,
    /// Standard deviation of the initial matrices' entries (must be above 0: with `A = 0` the
    /// first corrective move is zero and nothing is learned).
    pub matrix_std: f64,
    /// How far in front of the gripper centre the controlled point lies (0: reaching; the grasp
    /// strategy slides it out). Gripper task only.
    pub slide: f64,
    /// Which movements a training step makes and learns from.
    pub training: Training,
}

/// Testing with learning paused.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluationConfig {
    /// Test after every this many training steps (and before the first).
    pub every: usize,
    /// Number of test cylinders, drawn once.
    pub cylinders: usize,
    /// Seed of the test set.
    pub seed: u64,
    /// Corrective moves after the gross move in a test (1 in the paper).
    pub corrections: usize,
}

/// What the figures show.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FiguresConfig {
    /// Steps at which the network is drawn (the last step is always added).
    pub snapshots: Vec<usize>,
    /// Lattice coordinates, in the top level, of the node whose sub-lattice Fig. 12.6 shows.
    pub subnet: Vec<usize>,
}

/// A whole experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Name, for reports.
    pub name: String,
    /// Seed of the network's initial state and of the training cylinders.
    pub seed: u64,
    /// Number of training steps (`t_max` of the schedules).
    pub steps: usize,
    /// Which arm learns.
    pub task: Task,
    /// Arm, cameras, workspace, cylinders.
    pub world: WorldConfig,
    /// The nested map.
    pub network: NetworkConfig,
    /// Outputs and movements.
    pub learner: LearnerConfig,
    /// Tests.
    pub evaluation: EvaluationConfig,
    /// Figures.
    pub figures: FiguresConfig,
    /// The grasp strategy, tested after training (gripper task only); absent: no grasps.
    #[serde(default)]
    pub grasp: Option<GraspConfig>,
}

/// A config value that does not make sense, with its field path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConfigError {
    /// Field path, e.g. `network.levels[1].shape[0]`.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

impl ConfigError {
    /// An error at `path`.
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self { path: path.into(), message: message.into() }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

impl std::error::Error for ConfigError {}

/// An experiment file that cannot be used: it cannot be read, does not parse, or does not
/// validate. Displays as `path:line:col: message` (syntax, unknown fields, wrong types) or
/// `path: field.path: message` (semantic checks).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LoadError {
    /// The file.
    pub path: std::path::PathBuf,
    /// Line and column (1-based) of a parse error.
    pub position: Option<(usize, usize)>,
    /// The field of a semantic error.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some((line, col)) = self.position {
            write!(f, ":{line}:{col}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": {field}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for LoadError {}

impl ExperimentConfig {
    /// Parses an experiment from RON text (`path` only names it in errors) and validates it.
    ///
    /// # Errors
    /// A [`LoadError`] with the line and column of a parse error, or the field of a semantic
    /// one.
    pub fn from_ron(text: &str, path: &std::path::Path) -> Result<Self, LoadError> {
        let config: Self = ron::from_str(text).map_err(|e| LoadError {
            path: path.to_owned(),
            position: Some((e.span.start.line, e.span.start.col)),
            field: None,
            message: e.code.to_string(),
        })?;
        config.validate().map_err(|e| LoadError {
            path: path.to_owned(),
            position: None,
            field: Some(e.path),
            message: e.message,
        })?;
        Ok(config)
    }

    /// Reads, parses and validates an experiment file.
    ///
    /// # Errors
    /// As [`ExperimentConfig::from_ron`], and if the file cannot be read.
    pub fn load(path: &std::path::Path) -> Result<Self, LoadError> {
        let text = std::fs::read_to_string(path).map_err(|e| LoadError {
            path: path.to_owned(),
            position: None,
            field: None,
            message: e.to_string(),
        })?;
        Self::from_ron(&text, path)
    }
}

fn finite_non_negative(path: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(path, format!("{v} must be finite and not negative")))
    }
}

impl ExperimentConfig {
    /// Checks everything that parsing cannot: sizes, rates, slices, evaluation settings, and
    /// the world (see [`crate::World::new`]).
    ///
    /// # Errors
    /// The first problem, with its field path.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.steps == 0 {
            return Err(ConfigError::new("steps", "must be at least 1"));
        }
        crate::World::new(&self.world)?;
        let hierarchy = self.network.hierarchy(self.task.input_dim());
        hierarchy.validate().map_err(|e| {
            let path = if e.path == "input_dim" { "task".to_owned() } else { format!("network.{}", e.path) };
            ConfigError::new(path, e.message)
        })?;
        for (k, level) in self.network.levels.iter().enumerate() {
            if let LevelInit::Uniform { low, high } = level.init
                && !(low.is_finite() && high.is_finite() && low <= high)
            {
                return Err(ConfigError::new(
                    format!("network.levels[{k}].init"),
                    format!("uniform bounds {low}..{high} must be finite with low <= high"),
                ));
            }
        }
        let c = self.network.cutoff;
        if !(c.is_finite() && (0.0..1.0).contains(&c)) {
            return Err(ConfigError::new("network.cutoff", format!("{c} must be in [0, 1)")));
        }
        let l = &self.learner;
        l.output_rate.validate("learner.output_rate").map_err(|e| ConfigError::new(e.path, e.message))?;
        if !(l.delta1.is_finite() && l.delta1 > 0.0) {
            return Err(ConfigError::new(
                "learner.delta1",
                format!("{} must be finite and positive", l.delta1),
            ));
        }
        finite_non_negative("learner.min_dv_norm2", l.min_dv_norm2)?;
        if l.initial_posture.len() != self.task.joints() {
            return Err(ConfigError::new(
                "learner.initial_posture",
                format!("{} angles for an arm of {} joints", l.initial_posture.len(), self.task.joints()),
            ));
        }
        if let Some(i) = l.initial_posture.iter().position(|v| !v.is_finite()) {
            return Err(ConfigError::new(format!("learner.initial_posture[{i}]"), "not finite"));
        }
        finite_non_negative("learner.posture_noise", l.posture_noise)?;
        if !(l.matrix_std.is_finite() && l.matrix_std > 0.0) {
            return Err(ConfigError::new(
                "learner.matrix_std",
                format!("{} must be finite and positive: with A = 0 nothing is learned", l.matrix_std),
            ));
        }
        finite_non_negative("learner.slide", l.slide)?;
        if self.task == Task::Wrist && l.slide != 0.0 {
            return Err(ConfigError::new(
                "learner.slide",
                "the arm without gripper has no axis to slide along",
            ));
        }
        if let Training::Approach { gain } = l.training {
            if self.task != Task::Gripper {
                return Err(ConfigError::new("learner.training", "the approach needs the arm with gripper"));
            }
            if !(gain.is_finite() && gain > 0.0) {
                return Err(ConfigError::new(
                    "learner.training.gain",
                    format!("{gain} must be finite and positive"),
                ));
            }
        }
        if let Some(g) = &self.grasp {
            self.validate_grasp(g)?;
        }
        let e = &self.evaluation;
        if e.every == 0 {
            return Err(ConfigError::new("evaluation.every", "must be at least 1"));
        }
        if e.cylinders == 0 {
            return Err(ConfigError::new("evaluation.cylinders", "must be at least 1"));
        }
        if e.corrections == 0 {
            return Err(ConfigError::new(
                "evaluation.corrections",
                "must be at least 1 (the error is measured after a corrective move)",
            ));
        }
        if let Some(i) = self.figures.snapshots.iter().position(|&s| s > self.steps) {
            return Err(ConfigError::new(
                format!("figures.snapshots[{i}]"),
                format!("step {} is after the last step {}", self.figures.snapshots[i], self.steps),
            ));
        }
        let top = &self.network.levels[0].shape;
        if self.figures.subnet.len() != top.len() {
            return Err(ConfigError::new(
                "figures.subnet",
                format!(
                    "{} coordinates for a top lattice of dimension {}",
                    self.figures.subnet.len(),
                    top.len()
                ),
            ));
        }
        if let Some(i) = self.figures.subnet.iter().zip(top).position(|(c, s)| c >= s) {
            return Err(ConfigError::new(
                format!("figures.subnet[{i}]"),
                format!("{} is outside the lattice side {}", self.figures.subnet[i], top[i]),
            ));
        }
        Ok(())
    }

    /// The chapter-12 experiment of the seed (section 12.6) in the design brief's world: a
    /// 4x7x2 super-lattice of 3x3 sub-lattices, the seed's schedule, 10,000 steps, tests of
    /// 1000 cylinders every 100 steps. `configs/chapter12.ron` holds the same numbers.
    #[must_use]
    pub fn chapter12() -> Self {
        let exp = Schedule::exponential;
        let level = |shape: Vec<usize>, input: Range<usize>, width: Schedule, init: LevelInit| LevelConfig {
            shape,
            input,
            rate: exp(1.0, 0.01),
            width,
            output_width: exp(1.0, 0.3),
            init,
        };
        Self {
            name: "chapter12".into(),
            seed: 1,
            steps: 10_000,
            task: Task::Gripper,
            world: WorldConfig::default(),
            network: NetworkConfig {
                levels: vec![
                    level(vec![4, 7, 2], 0..4, exp(1.5, 0.3), LevelInit::Samples),
                    level(vec![3, 3], 4..8, exp(1.0, 0.1), LevelInit::Uniform { low: -1.0, high: 1.0 }),
                ],
                cutoff: 0.0,
            },
            learner: LearnerConfig {
                output_rate: exp(0.8, 0.4),
                delta1: 1.0,
                min_dv_norm2: 1e-14,
                initial_posture: vec![0.0, 0.6, -2.0, 1.2, 0.0],
                posture_noise: 0.1,
                matrix_std: 0.1,
                slide: 0.0,
                training: Training::Reach,
            },
            evaluation: EvaluationConfig { every: 100, cylinders: 1000, seed: 1_000_001, corrections: 1 },
            figures: FiguresConfig { snapshots: vec![0, 1000], subnet: vec![1, 3, 0] },
            grasp: None,
        }
    }

    fn validate_grasp(&self, g: &GraspConfig) -> Result<(), ConfigError> {
        if self.task != Task::Gripper {
            return Err(ConfigError::new("grasp", "grasps need the arm with gripper"));
        }
        if g.rest_posture.len() != 5 {
            return Err(ConfigError::new(
                "grasp.rest_posture",
                format!("{} angles for 5 joints", g.rest_posture.len()),
            ));
        }
        if let Some(i) = g.rest_posture.iter().position(|v| !v.is_finite()) {
            return Err(ConfigError::new(format!("grasp.rest_posture[{i}]"), "not finite"));
        }
        for (field, v) in [("gain_base", g.gain_base), ("gain_step", g.gain_step), ("tolerance", g.tolerance)]
        {
            finite_non_negative(&format!("grasp.{field}"), v)?;
        }
        for (field, v) in [("gain_max", g.gain_max), ("path_resolution", g.path_resolution)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::new(
                    format!("grasp.{field}"),
                    format!("{v} must be finite and positive"),
                ));
            }
        }
        if g.gain_base + g.gain_step <= 0.0 {
            return Err(ConfigError::new("grasp.gain_base", "the first approach move has step size 0"));
        }
        if g.max_moves == 0 {
            return Err(ConfigError::new("grasp.max_moves", "must be at least 1"));
        }
        if !(g.success_angle_deg.is_finite() && g.success_angle_deg > 0.0 && g.success_angle_deg <= 90.0) {
            return Err(ConfigError::new(
                "grasp.success_angle_deg",
                format!("{} must be in (0, 90]", g.success_angle_deg),
            ));
        }
        Ok(())
    }

    /// Index in the top level of the node [`FiguresConfig::subnet`] names (row-major).
    #[must_use]
    pub fn subnet_index(&self) -> usize {
        let shape = &self.network.levels[0].shape;
        self.figures.subnet.iter().zip(shape).fold(0, |acc, (c, s)| acc * s + c)
    }
}
