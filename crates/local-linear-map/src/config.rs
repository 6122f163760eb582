//! The controller's own config: the network, its schedules, the learning rule and the initial
//! state. [`ControllerParams`] is the plain, serialisable form; [`ControllerParams::check`]
//! turns it into a [`ControllerConfig`], the only form a [`crate::Learner`] takes, so nothing
//! downstream validates again.

use nalgebra::{DefaultAllocator, Dim, Dyn, OVector, U1};
use nested_som::{CheckedHierarchy, HierarchySpec, Schedule, SharedSlice};
use serde::{Deserialize, Serialize};

use crate::{ConfigError, Dims, LearningRule, NeighbourTargets, Precision};

mod network;

pub use network::{LevelInit, LevelParams, NetworkParams};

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
    /// Added to `|dv|^2` in the denominator of the matrices' update (12.15),
    /// `A* = A + (dphi - A dv) dv^T / (|dv|^2 + dv_damping)`, in `[0, MAX_DV_DAMPING]`; 0 (the
    /// book's rule) by default. Why: the update divides by `|dv|^2`, so a move that barely
    /// changes the signal (at a joint limit, near a singular posture) changes the matrix
    /// enormously; on redundant arms that makes most runs diverge. `min_dv_norm2` skips the
    /// smallest moves; the damping shrinks the update of the small ones above it.
    #[serde(default)]
    pub dv_damping: f64,
    /// Standard deviation (rad) of Gaussian noise added to each joint of a training step's
    /// corrective move, in `[0, MAX_EXPLORATION]`; 0 (the book's rule, and nothing drawn from
    /// the random generator) by default. The noisy move is the one made and learned from
    /// (`dphi = A (u~ - v~) + noise`, `dv` sensed after it). Why: every noise-free corrective
    /// move lies in the column space of `A`, and the rank-one update changes `A` only within
    /// it, so without exploration a leaf never learns the directions its own moves cannot show.
    #[serde(default)]
    pub exploration: f64,
    /// Weight, in `[0, 1]`, of learning from what each training move reached: the posture of the
    /// gross and of the corrective move, and the signal observed there, are an exact pair of a
    /// target the plant accepts as one ([`crate::Plant::reached_target`]), so each moves the
    /// outputs of that signal's winner and its neighbours toward that posture (12.11, at this
    /// weight times the output rate, the weight falling linearly to 0 as the output schedules
    /// run out; the map's weights and matrices are not moved). 0 (the book's rule, off) by
    /// default. Why: it learns from two more samples a step, with no move of its own; it falls
    /// off because what a move reaches is a slightly different target from a presented one
    /// (the lights' image vector is not the cylinder's), which matters once the errors are
    /// small.
    #[serde(default)]
    pub hindsight: f64,
}

/// A checked [`ControllerParams`] for signals of dimension `I` and `O` joints (each `Const`
/// or `Dyn`). Made only by [`ControllerParams::check`] (or its variants); fields private, so
/// an invalid one cannot exist.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerConfig<I: Dim, O: Dim>
where
    DefaultAllocator: Dims<I, O>,
{
    params: ControllerParams,
    hierarchy: CheckedHierarchy,
    /// The signal dimension, equal to the hierarchy's input dimension.
    inputs: I,
    /// The number of joints, at least 1, equal to the initial posture's length.
    joints: O,
    initial_posture: OVector<f64, O>,
}

/// The largest initial output, output noise, matrix entry spread or uniform initial weight
/// accepted (in size): initial states beyond it leave every gross move far outside any plant's
/// range, and weights beyond it (signals are of order one) overflow the winner search's squared
/// distances.
pub const MAX_INITIAL: f64 = 100.0;

/// The largest `dv_damping` accepted: signals are of order one, so `|dv|^2` is too, and a
/// damping of 100 already shrinks every update of the matrices a hundredfold.
pub const MAX_DV_DAMPING: f64 = 100.0;

/// The largest `exploration` accepted (rad): noise of 10 rad a joint is a random posture.
pub const MAX_EXPLORATION: f64 = 10.0;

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
    /// Checks everything, for signals of dimension `I` and `O` joints: steps, the network
    /// (shapes, slices within `I`, schedules, initial bounds, cut-off), the output rate, the
    /// rule and the initial state. A `Const` dimension is checked against the params (a
    /// level that reads past `I` names `input_dim`, an initial posture of another length than
    /// `O` `initial_posture`); a `Dyn` one is taken from them: the signal dimension as the
    /// largest end of a level's input slice, the joints as the initial posture's length (see
    /// [`ControllerParams::check_dims`] to give them, [`ControllerParams::check_dyn`] for both
    /// `Dyn`).
    ///
    /// # Errors
    /// The first problem, with its field path in these params (`network.levels[1].shape[0]`,
    /// `initial_posture`).
    pub fn check<I: Dim, O: Dim>(self) -> Result<ControllerConfig<I, O>, ConfigError>
    where
        DefaultAllocator: Dims<I, O>,
    {
        let inputs = I::try_to_usize()
            .unwrap_or_else(|| self.network.levels.iter().map(|l| l.input.end).max().unwrap_or(0));
        let joints = O::try_to_usize().unwrap_or(self.initial_posture.len());
        self.check_dims(I::from_usize(inputs), O::from_usize(joints))
    }

    /// [`ControllerParams::check`] with both dimensions chosen at run time (`Dyn`), taken from
    /// the params.
    ///
    /// # Errors
    /// As [`ControllerParams::check`].
    pub fn check_dyn(self) -> Result<ControllerConfig<Dyn, Dyn>, ConfigError> {
        self.check::<Dyn, Dyn>()
    }

    /// [`ControllerParams::check`] for the given dimensions (`Const` or `Dyn(n)`): `inputs`
    /// the signal dimension, `joints` the number of joints.
    ///
    /// # Errors
    /// As [`ControllerParams::check`].
    pub fn check_dims<I: Dim, O: Dim>(
        self,
        inputs: I,
        joints: O,
    ) -> Result<ControllerConfig<I, O>, ConfigError>
    where
        DefaultAllocator: Dims<I, O>,
    {
        let (input_dim, out) = (inputs.value(), joints.value());
        if self.steps == 0 {
            return Err(ConfigError::new("steps", "must be at least 1"));
        }
        let hierarchy = self
            .network
            .hierarchy(input_dim)
            .check()
            .and_then(|h| h.with_cutoff(self.network.cutoff))
            .map_err(|e| {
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
        if self.initial_posture.len() != out {
            return Err(ConfigError::new(
                "initial_posture",
                format!("{} angles for an arm of {out} joints", self.initial_posture.len()),
            ));
        }
        if out == 0 {
            return Err(ConfigError::new("initial_posture", "empty: an arm needs at least one joint"));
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
        ConfigError::finite_non_negative("dv_damping", self.dv_damping)?;
        if self.dv_damping > MAX_DV_DAMPING {
            return Err(ConfigError::new(
                "dv_damping",
                format!(
                    "{:e} is larger than {MAX_DV_DAMPING}: the matrices would learn nothing",
                    self.dv_damping
                ),
            ));
        }
        ConfigError::finite_non_negative("exploration", self.exploration)?;
        if self.exploration > MAX_EXPLORATION {
            return Err(ConfigError::new(
                "exploration",
                format!(
                    "{:e} rad is larger than {MAX_EXPLORATION}: the moves would be random",
                    self.exploration
                ),
            ));
        }
        if !(self.hindsight.is_finite() && (0.0..=1.0).contains(&self.hindsight)) {
            return Err(ConfigError::new("hindsight", format!("{} must be in [0, 1]", self.hindsight)));
        }
        let initial_posture = OVector::<f64, O>::from_column_slice_generic(joints, U1, &self.initial_posture);
        Ok(ControllerConfig { params: self, hierarchy, inputs, joints, initial_posture })
    }
}

impl<I: Dim, O: Dim> ControllerConfig<I, O>
where
    DefaultAllocator: Dims<I, O>,
{
    /// The params it was made from.
    #[must_use]
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// The signal dimension `I`.
    #[must_use]
    pub fn inputs(&self) -> I {
        self.inputs
    }

    /// The number of joints `O` (at least 1).
    #[must_use]
    pub fn joints(&self) -> O {
        self.joints
    }

    /// The nested map's description (input dimension `I`).
    #[must_use]
    pub fn hierarchy(&self) -> &HierarchySpec {
        self.hierarchy.spec()
    }

    /// The nested map's description as checked, which the learner's map is built from.
    #[must_use]
    pub fn checked_hierarchy(&self) -> &CheckedHierarchy {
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
            dv_damping: self.params.dv_damping,
            neighbour_targets: self.params.neighbour_targets,
        }
    }

    /// The posture all outputs start near.
    #[must_use]
    pub fn initial_posture(&self) -> &OVector<f64, O> {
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

    /// Standard deviation (rad) of the exploration noise on a training step's corrective move
    /// (0: none).
    #[must_use]
    pub fn exploration(&self) -> f64 {
        self.params.exploration
    }

    /// Weight of learning from what each training move reached (0: off).
    #[must_use]
    pub fn hindsight(&self) -> f64 {
        self.params.hindsight
    }

    /// Training steps, `t_max` of the schedules (at least 1).
    #[must_use]
    pub fn steps(&self) -> usize {
        self.params.steps
    }
}
