//! Parameter schedules over training: the paper's exponential decay, constant and linear.

use serde::{Deserialize, Serialize};

use crate::SpecError;

/// How a parameter (a learning rate or a neighbourhood width) changes over training, as a
/// function of the progress `t / t_max` in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Schedule {
    /// The same value throughout.
    Constant(f64),
    /// `start (end / start)^(t / t_max)`, the schedule of Ritter, Martinetz and Schulten.
    /// Both values must be positive.
    Exponential {
        /// Value at `t = 0`.
        start: f64,
        /// Value at `t = t_max`.
        end: f64,
    },
    /// `start + (end - start) t / t_max`.
    Linear {
        /// Value at `t = 0`.
        start: f64,
        /// Value at `t = t_max`.
        end: f64,
    },
}

impl Schedule {
    /// The paper's schedule from `start` to `end`.
    #[must_use]
    pub const fn exponential(start: f64, end: f64) -> Self {
        Self::Exponential { start, end }
    }

    /// The value at `progress = t / t_max`; progress outside `[0, 1]` is clamped.
    #[must_use]
    pub fn value(&self, progress: f64) -> f64 {
        let p = progress.clamp(0.0, 1.0);
        match *self {
            Self::Constant(v) => v,
            Self::Exponential { start, end } => start * (end / start).powf(p),
            Self::Linear { start, end } => start + (end - start) * p,
        }
    }

    /// Checks that the values are finite and positive.
    ///
    /// # Errors
    /// A [`SpecError`] at `path` naming the offending value.
    pub fn validate(&self, path: &str) -> Result<(), SpecError> {
        let check = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SpecError::new(format!("{path}{field}"), format!("{v} must be finite and positive")))
            }
        };
        match *self {
            Self::Constant(v) => check("", v),
            Self::Exponential { start, end } | Self::Linear { start, end } => {
                check(".start", start)?;
                check(".end", end)
            }
        }
    }
}
