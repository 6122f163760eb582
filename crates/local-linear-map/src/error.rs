//! The controller's errors: a config or saved state that does not fit, a trial that could not
//! be carried out, an initial state that could not be drawn.

use std::fmt;

/// A config value, or a saved state, that does not make sense: its field path and what is
/// wrong.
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

    /// `Ok` if `v` is finite and not negative, else an error at `path` naming the value.
    ///
    /// # Errors
    /// As described.
    pub fn finite_non_negative(path: &str, v: f64) -> Result<(), Self> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(Self::new(path, format!("{v} must be finite and not negative")))
        }
    }

    /// `Ok` if `v` is finite and positive, else an error at `path` naming the value.
    ///
    /// # Errors
    /// As described.
    pub fn finite_positive(path: &str, v: f64) -> Result<(), Self> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(Self::new(path, format!("{v} must be finite and positive")))
        }
    }

    /// The same error, its path under `prefix` (`prefix.path`, or `prefix` for an empty path).
    #[must_use]
    pub fn under(self, prefix: &str) -> Self {
        let path = if self.path.is_empty() { prefix.to_owned() } else { format!("{prefix}.{}", self.path) };
        Self { path, message: self.message }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

impl std::error::Error for ConfigError {}

impl From<nested_som::SpecError> for ConfigError {
    fn from(e: nested_som::SpecError) -> Self {
        Self { path: e.path, message: e.message }
    }
}

/// Why a trial (or a training step) could not be carried out; `E` is the plant's
/// [`crate::Plant::Error`].
#[derive(Clone, Debug, PartialEq)]
pub enum TrialError<E> {
    /// The plant could not sense the target.
    TargetUnseen(E),
    /// The plant could not sense its end effector after a move.
    EffectorUnseen(E),
    /// A signal (or the winning leaf's output) held a NaN or an infinity; nothing is learned
    /// from it.
    NotFinite,
}

impl<E: fmt::Display> fmt::Display for TrialError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TargetUnseen(e) => write!(f, "target not sensed: {e}"),
            Self::EffectorUnseen(e) => write!(f, "end effector not sensed: {e}"),
            Self::NotFinite => write!(f, "a signal or output is not finite"),
        }
    }
}

impl<E: fmt::Debug + fmt::Display> std::error::Error for TrialError<E> {}

/// Why the initial state could not be drawn.
#[derive(Clone, Debug, PartialEq)]
pub enum InitError<E> {
    /// A level initialised from samples found no target the plant could sense in
    /// [`crate::INIT_DRAWS`] draws in a row; the last error is kept.
    NoSensedTarget {
        /// The level being initialised.
        level: usize,
        /// Why the last target drawn was not sensed.
        last: E,
    },
}

impl<E: fmt::Display> fmt::Display for InitError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoSensedTarget { level, last } => write!(
                f,
                "level {level} is initialised from samples, but none of {} targets in a row was sensed (the last: {last})",
                crate::INIT_DRAWS
            ),
        }
    }
}

impl<E: fmt::Debug + fmt::Display> std::error::Error for InitError<E> {}
