//! The grasp strategy's settings: [`GraspConfig`], the plain serialisable form, and
//! [`GraspStrategy`], the checked form the grasp trial takes.

use kinematics::Joints;
use local_linear_map::ConfigError;
use serde::{Deserialize, Serialize};

/// The grasp strategy of section 12.7 and its tests, unchecked.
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

/// The finest path resolution accepted (10 micrometres): finer paths would need more postures
/// than [`crate::collision::MAX_PATH_CHECKS`] for ordinary moves.
pub const MIN_PATH_RESOLUTION: f64 = 1e-5;

/// A checked [`GraspConfig`]: made only by [`GraspConfig::check`].
#[derive(Clone, Debug, PartialEq)]
pub struct GraspStrategy {
    config: GraspConfig,
    rest: Joints,
}

impl GraspConfig {
    /// Checks every setting: a finite rest posture of 5 angles, gains that are finite, not
    /// negative and not all zero, a positive cap and path resolution, at least one move, a
    /// success angle in (0, 90].
    ///
    /// # Errors
    /// The first problem, with its field path under `grasp`.
    pub fn check(self) -> Result<GraspStrategy, ConfigError> {
        if self.rest_posture.len() != 5 {
            return Err(ConfigError::new(
                "grasp.rest_posture",
                format!("{} angles for 5 joints", self.rest_posture.len()),
            ));
        }
        if let Some(i) = self.rest_posture.iter().position(|v| !v.is_finite()) {
            return Err(ConfigError::new(format!("grasp.rest_posture[{i}]"), "not finite"));
        }
        if let Some(i) = self.rest_posture.iter().position(|v| v.abs() > local_linear_map::MAX_INITIAL) {
            return Err(ConfigError::new(
                format!("grasp.rest_posture[{i}]"),
                format!(
                    "{:e} is larger than {} in size",
                    self.rest_posture[i],
                    local_linear_map::MAX_INITIAL
                ),
            ));
        }
        for (field, v) in
            [("gain_base", self.gain_base), ("gain_step", self.gain_step), ("tolerance", self.tolerance)]
        {
            ConfigError::finite_non_negative(&format!("grasp.{field}"), v)?;
        }
        for (field, v) in [("gain_max", self.gain_max), ("path_resolution", self.path_resolution)] {
            ConfigError::finite_positive(&format!("grasp.{field}"), v)?;
        }
        if self.path_resolution < MIN_PATH_RESOLUTION {
            return Err(ConfigError::new(
                "grasp.path_resolution",
                format!("{:e} m is finer than the limit of {MIN_PATH_RESOLUTION} m", self.path_resolution),
            ));
        }
        if self.gain_base + self.gain_step <= 0.0 {
            return Err(ConfigError::new("grasp.gain_base", "the first approach move has step size 0"));
        }
        if self.max_moves == 0 {
            return Err(ConfigError::new("grasp.max_moves", "must be at least 1"));
        }
        let a = self.success_angle_deg;
        if !(a.is_finite() && a > 0.0 && a <= 90.0) {
            return Err(ConfigError::new("grasp.success_angle_deg", format!("{a} must be in (0, 90]")));
        }
        let rest = Joints::from_column_slice(&self.rest_posture);
        Ok(GraspStrategy { config: self, rest })
    }
}

impl GraspStrategy {
    /// The settings.
    #[must_use]
    pub fn config(&self) -> &GraspConfig {
        &self.config
    }

    /// The rest posture.
    #[must_use]
    pub fn rest_posture(&self) -> &Joints {
        &self.rest
    }
}
