//! Reading an experiment file: RON with unknown fields rejected, errors that name the file and
//! the line and column (syntax, unknown fields, wrong types) or the field (the check).

use std::fmt;
use std::path::{Path, PathBuf};

use local_linear_map::ConfigError;

use crate::{Experiment, ExperimentConfig};

/// An experiment file that cannot be used: it cannot be read, does not parse, or does not
/// check. Displays as `path:line:col: message` (syntax, unknown fields, wrong types) or
/// `path: field.path: message` (the check).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LoadError {
    /// The file.
    pub path: PathBuf,
    /// Line and column (1-based) of a parse error.
    pub position: Option<(usize, usize)>,
    /// The field of a semantic error.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl LoadError {
    /// A check's error for the file at `path`.
    #[must_use]
    pub fn checked(path: &Path, e: ConfigError) -> Self {
        Self { path: path.to_owned(), position: None, field: Some(e.path), message: e.message }
    }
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
    /// Parses an experiment from RON text, unchecked (`path` names it in errors, and a relative
    /// URDF file a task names is taken from its folder if such a file is there): for callers that
    /// change it before [`ExperimentConfig::check`].
    ///
    /// # Errors
    /// A [`LoadError`] with the line and column of the parse error.
    pub fn parse(text: &str, path: &Path) -> Result<Self, LoadError> {
        // A byte-order mark, as some editors write, is not part of the RON text.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut config: Self = ron::from_str(text).map_err(|e| LoadError {
            path: path.to_owned(),
            position: Some((e.span.start.line, e.span.start.col)),
            field: None,
            message: e.code.to_string(),
        })?;
        // A file a task names is taken from the experiment file's folder.
        if let crate::Task::Urdf(u) = &mut config.task {
            u.file = u.resolved(path.parent().unwrap_or(Path::new("")));
        }
        Ok(config)
    }

    /// Reads and parses an experiment file, unchecked. Only a regular file of at most
    /// [`MAX_CONFIG_FILE_BYTES`](crate::limits::MAX_CONFIG_FILE_BYTES) is read (a pipe or a
    /// device could block or never end), and no more than that of one that grows meanwhile.
    ///
    /// # Errors
    /// If the file cannot be read, is not a regular file or is too large, and as
    /// [`ExperimentConfig::parse`].
    pub fn read(path: &Path) -> Result<Self, LoadError> {
        use std::io::Read as _;
        let max = crate::limits::MAX_CONFIG_FILE_BYTES;
        let fail =
            |message: String| LoadError { path: path.to_owned(), position: None, field: None, message };
        let meta = std::fs::metadata(path).map_err(|e| fail(e.to_string()))?;
        if !meta.is_file() {
            return Err(fail("not a regular file".into()));
        }
        if meta.len() > max {
            return Err(fail(format!(
                "{} bytes is more than the limit of {max} bytes an experiment file may hold",
                meta.len()
            )));
        }
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(max + 1).read_to_end(&mut bytes))
            .map_err(|e| fail(e.to_string()))?;
        if bytes.len() as u64 > max {
            return Err(fail(format!(
                "holds more than the limit of {max} bytes an experiment file may hold"
            )));
        }
        let text = String::from_utf8(bytes).map_err(|e| fail(format!("not UTF-8 text: {e}")))?;
        Self::parse(&text, path)
    }
}

impl Experiment {
    /// Parses and checks an experiment from RON text (`path` only names it in errors).
    ///
    /// # Errors
    /// A [`LoadError`] with the line and column of a parse error, or the field of a check's.
    pub fn from_ron(text: &str, path: &Path) -> Result<Self, LoadError> {
        ExperimentConfig::parse(text, path)?.check().map_err(|e| LoadError::checked(path, e))
    }

    /// Reads, parses and checks an experiment file.
    ///
    /// # Errors
    /// As [`Experiment::from_ron`], and if the file cannot be read.
    pub fn load(path: &Path) -> Result<Self, LoadError> {
        ExperimentConfig::read(path)?.check().map_err(|e| LoadError::checked(path, e))
    }
}
