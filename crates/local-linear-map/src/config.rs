//! The controller's own config: the network, its schedules, the learning rule and the initial
//! state. [`ControllerParams`] is the plain, serialisable form; [`ControllerParams::check`]
//! turns it into a [`ControllerConfig`], the only form a [`crate::Learner`] takes, so nothing
//! downstream validates again.

use std::ops::Range;

use nalgebra::SVector;
use nested_som::{HierarchySpec, LevelSpec, Schedule, SharedSlice};
use serde::{Deserialize, Serialize};

use crate::{ConfigError, LearningRule, NeighbourTargets, Precision};

/// How a level's weights start.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum LevelInit {
    /// Each node at the level's slice of the signal of a random target (for the position
    /// levels of the arm: the images of a random workspace point).
    Samples,
    /// Each component uniform in `[low, high)`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
}

/// One level of the network: its lattice, the slice of the signal it sees, its schedules and
/// how its weights start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelParams {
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
pub struct NetworkParams {
    /// Levels, top (coarsest) first.
    pub levels: Vec<LevelParams>,
    /// Neighbourhood weights below this are skipped; 0 is exact.
    pub cutoff: f64,
    /// Which level's weights a shared input component of a leaf's reference point `w~` takes
    /// (deep hierarchies only: see [`nested_som::SharedSlice`]); the coarsest by default.
    #[serde(default)]
    pub shared_slice: SharedSlice,
}

impl NetworkParams {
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

/// Everything a learner needs, unchecked: the network, the output rate `eps'` of (12.11), the
/// rule of (12.10), the initial outputs and matrices, and the number of training steps over
/// which the schedules run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerParams {
    /// The nested map.
    pub network: NetworkParams,
    /// Learning rate `eps'` of the outputs (12.11).
    pub output_rate: Schedule,
    /// `delta1` of (12.10); the optimal value is 1.
    pub delta1: f64,
    /// The matrices are not learned when `|dv|^2` falls below this.
    pub min_dv_norm2: f64,
    /// Posture all outputs `phi` start near, one value per joint.
    pub initial_posture: Vec<f64>,
    /// Standard deviation of the Gaussian noise added to each initial output.
    pub posture_noise: f64,
    /// Standard deviation of the initial matrices' entries (above 0: with `A = 0` the first
    /// corrective move is zero and nothing is learned).
    pub matrix_std: f64,
    /// Number of training steps, `t_max` of every schedule.
    pub steps: usize,
    /// The outputs' targets in (12.11); the book's by default.
    #[serde(default)]
    pub neighbour_targets: NeighbourTargets,
    /// How the outputs and matrices are stored; f64 by default.
    #[serde(default)]
    pub precision: Precision,
}

/// A checked [`ControllerParams`] for signals of dimension `IN` and `OUT` joints. Made only by
/// [`ControllerParams::check`]; fields private, so an invalid one cannot exist.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerConfig<const IN: usize, const OUT: usize> {
    params: ControllerParams,
    hierarchy: HierarchySpec,
    initial_posture: SVector<f64, OUT>,
}

/// The largest initial output, output noise, matrix entry spread or uniform initial weight
/// accepted (in size): initial states beyond it leave every gross move far outside any plant's
/// range, and weights beyond it (signals are of order one) overflow the winner search's squared
/// distances.
pub const MAX_INITIAL: f64 = 100.0;

/// A learning rate must stay in `(0, 1]`: above 1 an update overshoots its target.
fn check_rate(path: &str, rate: Schedule) -> Result<(), ConfigError> {
    let largest = match rate {
        Schedule::Constant(v) => v,
        Schedule::Exponential { start, end } | Schedule::Linear { start, end } => start.max(end),
    };
    if largest > 1.0 {
        return Err(ConfigError::new(
            path,
            format!("reaches {largest}: a learning rate above 1 overshoots its target"),
        ));
    }
    Ok(())
}

impl ControllerParams {
    /// Checks everything, for signals of dimension `IN` and `OUT` joints: steps, the network
    /// (shapes, slices within `IN`, schedules, initial bounds, cut-off), the output rate, the
    /// rule and the initial state.
    ///
    /// # Errors
    /// The first problem, with its field path in these params (`network.levels[1].shape[0]`,
    /// `initial_posture`); a level that reads past `IN` names `input_dim`.
    pub fn check<const IN: usize, const OUT: usize>(self) -> Result<ControllerConfig<IN, OUT>, ConfigError> {
        if self.steps == 0 {
            return Err(ConfigError::new("steps", "must be at least 1"));
        }
        let hierarchy = self.network.hierarchy(IN);
        hierarchy.validate().map_err(|e| {
            let e = ConfigError::from(e);
            if e.path == "input_dim" { e } else { e.under("network") }
        })?;
        for (k, level) in self.network.levels.iter().enumerate() {
            if let LevelInit::Uniform { low, high } = level.init {
                if !(low.is_finite() && high.is_finite() && low <= high) {
                    return Err(ConfigError::new(
                        format!("network.levels[{k}].init"),
                        format!("uniform bounds {low}..{high} must be finite with low <= high"),
                    ));
                }
                if low.abs() > MAX_INITIAL || high.abs() > MAX_INITIAL {
                    return Err(ConfigError::new(
                        format!("network.levels[{k}].init"),
                        format!(
                            "uniform bounds {low:e}..{high:e} must lie within [-{MAX_INITIAL}, {MAX_INITIAL}] (the signals are of order one)"
                        ),
                    ));
                }
            }
        }
        for (k, level) in self.network.levels.iter().enumerate() {
            check_rate(&format!("network.levels[{k}].rate"), level.rate)?;
        }
        let c = self.network.cutoff;
        if !(c.is_finite() && (0.0..1.0).contains(&c)) {
            return Err(ConfigError::new("network.cutoff", format!("{c} must be in [0, 1)")));
        }
        self.output_rate.validate("output_rate")?;
        check_rate("output_rate", self.output_rate)?;
        ConfigError::finite_positive("delta1", self.delta1)?;
        if self.delta1 >= 2.0 {
            return Err(ConfigError::new(
                "delta1",
                format!("{} must be below 2: the estimate (12.10) overshoots and diverges", self.delta1),
            ));
        }
        ConfigError::finite_non_negative("min_dv_norm2", self.min_dv_norm2)?;
        if self.initial_posture.len() != OUT {
            return Err(ConfigError::new(
                "initial_posture",
                format!("{} angles for an arm of {OUT} joints", self.initial_posture.len()),
            ));
        }
        if let Some(i) = self.initial_posture.iter().position(|v| !v.is_finite()) {
            return Err(ConfigError::new(format!("initial_posture[{i}]"), "not finite"));
        }
        if let Some(i) = self.initial_posture.iter().position(|v| v.abs() > MAX_INITIAL) {
            return Err(ConfigError::new(
                format!("initial_posture[{i}]"),
                format!("{:e} is larger than {MAX_INITIAL} in size", self.initial_posture[i]),
            ));
        }
        ConfigError::finite_non_negative("posture_noise", self.posture_noise)?;
        if self.posture_noise > MAX_INITIAL {
            return Err(ConfigError::new(
                "posture_noise",
                format!("{:e} is larger than {MAX_INITIAL}", self.posture_noise),
            ));
        }
        if !(self.matrix_std.is_finite() && self.matrix_std > 0.0) {
            return Err(ConfigError::new(
                "matrix_std",
                format!("{} must be finite and positive: with A = 0 nothing is learned", self.matrix_std),
            ));
        }
        if self.matrix_std > MAX_INITIAL {
            return Err(ConfigError::new(
                "matrix_std",
                format!("{:e} is larger than {MAX_INITIAL}", self.matrix_std),
            ));
        }
        let initial_posture = SVector::<f64, OUT>::from_column_slice(&self.initial_posture);
        Ok(ControllerConfig { params: self, hierarchy, initial_posture })
    }
}

impl<const IN: usize, const OUT: usize> ControllerConfig<IN, OUT> {
    /// The params it was made from.
    #[must_use]
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// The nested map's description (input dimension `IN`).
    #[must_use]
    pub fn hierarchy(&self) -> &HierarchySpec {
        &self.hierarchy
    }

    /// How each level's weights start, top first.
    pub fn level_inits(&self) -> impl Iterator<Item = LevelInit> + '_ {
        self.params.network.levels.iter().map(|l| l.init)
    }

    /// The neighbourhood cut-off, in `[0, 1)`.
    #[must_use]
    pub fn cutoff(&self) -> f64 {
        self.params.network.cutoff
    }

    /// The output rate `eps'` of (12.11).
    #[must_use]
    pub fn output_rate(&self) -> Schedule {
        self.params.output_rate
    }

    /// Which level's weights a shared component of a reference point takes.
    #[must_use]
    pub fn shared_slice(&self) -> SharedSlice {
        self.params.network.shared_slice
    }

    /// The rule of (12.10).
    #[must_use]
    pub fn rule(&self) -> LearningRule {
        LearningRule {
            delta1: self.params.delta1,
            min_dv_norm2: self.params.min_dv_norm2,
            neighbour_targets: self.params.neighbour_targets,
        }
    }

    /// The posture all outputs start near.
    #[must_use]
    pub fn initial_posture(&self) -> &SVector<f64, OUT> {
        &self.initial_posture
    }

    /// Standard deviation of the noise on the initial outputs.
    #[must_use]
    pub fn posture_noise(&self) -> f64 {
        self.params.posture_noise
    }

    /// Standard deviation of the initial matrices' entries (above 0).
    #[must_use]
    pub fn matrix_std(&self) -> f64 {
        self.params.matrix_std
    }

    /// Training steps, `t_max` of the schedules (at least 1).
    #[must_use]
    pub fn steps(&self) -> usize {
        self.params.steps
    }
}
