//! `run_experiment`: an experiment file run as `cargo xtask run` runs it, without files written.

use std::path::Path;
use std::time::Instant;

use experiment::limits::{Budget, MAX_SECONDS};
use experiment::{Control, ExperimentConfig, LoadError, Outcome, RunOptions};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use crate::guarded;

/// Runs the experiment file at `path` (with `seed` and `steps` instead of the file's, if given)
/// and returns `summary.json`'s text and `metrics.csv`'s, as `cargo xtask run` would write
/// them. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (path, seed = None, steps = None))]
pub fn run_experiment(
    py: Python<'_>,
    path: &str,
    seed: Option<u64>,
    steps: Option<usize>,
) -> PyResult<(String, String)> {
    let file = Path::new(path);
    let mut config = ExperimentConfig::read(file).map_err(|e| {
        if e.position.is_none() && e.field.is_none() {
            PyOSError::new_err(e.to_string())
        } else {
            PyValueError::new_err(e.to_string())
        }
    })?;
    if let Some(seed) = seed {
        config.seed = seed;
    }
    if let Some(steps) = steps {
        if steps == 0 {
            return Err(PyValueError::new_err("steps: must be at least 1"));
        }
        config.steps = steps;
        config.figures.snapshots.retain(|&s| s <= steps);
    }
    let experiment = config
        .check_within(Budget { seconds: MAX_SECONDS })
        .map_err(|e| PyValueError::new_err(LoadError::checked(file, e).to_string()))?;
    py.detach(|| {
        guarded(|| {
            let start = Instant::now();
            let options = RunOptions { threads: 1, checkpoint_every: None };
            let outcome = experiment::run_with_options(&experiment, &options, &mut |_| Control::Continue)
                .map_err(|e| PyRuntimeError::new_err(format!("{path}: {e}")))?;
            let Outcome::Finished(report) = outcome else {
                return Err(PyRuntimeError::new_err(format!("{path}: the run stopped before its end")));
            };
            let mut summary = experiment::summary(experiment.config(), &report);
            summary["wall_time_s"] = start.elapsed().as_secs_f64().into();
            summary["wall_time_earlier_parts_s"] = 0.0.into();
            summary["threads"] = 1.into();
            let text =
                serde_json::to_string_pretty(&summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            Ok((text, experiment::metrics_csv(&report)))
        })
    })
}
