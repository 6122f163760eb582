//! `Controller`: local linear maps on a nested map, learning a plant that lives in Python, with
//! save and load that resume exactly. The learner itself is in `learner.rs`.

use local_linear_map::{ControllerParams, LearnerState};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use experiment::RngState;
use experiment::limits::MAX_CORRECTIONS;

use crate::learner::{AnyLearner, build_any, check_dimensions};
use crate::{Signals, budget, check_size, check_steps, floats, guarded, os_error, parse, read_text};

/// What `save` writes.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Saved {
    format_version: u32,
    inputs: usize,
    joints: usize,
    params: ControllerParams,
    learner: LearnerState,
    rng: RngState,
}

/// The one part of a saved controller that decides how much it allocates, the hierarchy of its
/// nested map, read (everything else skipped) and checked before the whole file is read.
#[derive(Deserialize)]
struct SavedSize {
    learner: SavedSizeLearner,
}

/// See [`SavedSize`].
#[derive(Deserialize)]
struct SavedSizeLearner {
    som: SavedSizeSom,
}

/// See [`SavedSize`].
#[derive(Deserialize)]
struct SavedSizeSom {
    spec: nested_som::HierarchySpec,
}

/// The version of the controller files this module writes and reads.
const SAVED_VERSION: u32 = 1;

/// Local linear maps on a nested map, learning the caller's plant from its own moves.
#[pyclass(module = "visuomotor._core")]
pub struct Controller {
    learner: Box<dyn AnyLearner>,
    params: ControllerParams,
    rng: ChaCha8Rng,
}

impl Controller {
    fn vector(&self, bytes: &[u8], n: usize, what: &str) -> PyResult<Vec<f64>> {
        floats(bytes, 1, n, what)
    }
}

/// Refuses more corrective moves than a test of an experiment may make.
fn check_corrections(corrections: usize) -> PyResult<()> {
    if corrections > MAX_CORRECTIONS {
        return Err(PyValueError::new_err(format!(
            "corrections: {corrections} is more than the limit of {MAX_CORRECTIONS}"
        )));
    }
    Ok(())
}

/// The caller's effector as a Rust function: it is called with a list of joint angles and
/// returns the signal's values.
fn effector_of<'py>(f: &'py Bound<'py, PyAny>) -> impl Fn(&[f64]) -> PyResult<Vec<f64>> + 'py {
    move |joints: &[f64]| f.call1((joints.to_vec(),))?.extract::<Vec<f64>>()
}

#[pymethods]
impl Controller {
    /// A controller of `inputs` signal dimensions (1 to 64) and `joints` joints (1 to 200) from
    /// `ControllerParams` as JSON or RON text; levels initialised from samples draw rows of
    /// `samples` (float64 bytes of a `(rows, inputs)` array).
    #[new]
    #[pyo3(signature = (params, inputs, joints, samples, rows, format = "json", seed = 0))]
    fn new(
        params: &str,
        inputs: usize,
        joints: usize,
        samples: &[u8],
        rows: usize,
        format: &str,
        seed: u64,
    ) -> PyResult<Self> {
        guarded(|| {
            check_dimensions(inputs, joints)?;
            let params: ControllerParams = parse(params, format, "params")?;
            let samples = floats(samples, rows, inputs, "samples")?;
            if rows == 0
                && params.network.levels.iter().any(|l| l.init == local_linear_map::LevelInit::Samples)
            {
                return Err(PyValueError::new_err(
                    "samples: a level starts from samples, and none are given",
                ));
            }
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let learner = build_any(inputs, joints, params.clone(), &samples, None, &mut rng)?;
            Ok(Self { learner, params, rng })
        })
    }

    /// Signal dimension.
    #[getter]
    fn inputs(&self) -> usize {
        self.learner.inputs()
    }

    /// Number of joints.
    #[getter]
    fn joints(&self) -> usize {
        self.learner.joints()
    }

    /// Whether the dimensions are compiled fixed (the pairs of `controller_dimensions()`) rather
    /// than chosen at run time.
    #[getter]
    fn fixed_size(&self) -> bool {
        self.learner.fixed_size()
    }

    /// Training steps taken.
    #[getter]
    fn step(&self) -> usize {
        self.learner.step()
    }

    /// Moves of the arm training has made: each posture commanded and observed (two a step, the
    /// gross move alone when its effector was not seen).
    #[getter]
    fn moves(&self) -> u64 {
        self.learner.moves()
    }

    /// Number of leaves (local linear maps).
    #[getter]
    fn leaf_count(&self) -> usize {
        self.learner.leaves()
    }

    /// One training step on a target signal (float64 bytes): gross move, one corrective move,
    /// learning. Returns the winning leaf.
    fn train_step(&mut self, target: &[u8], effector: &Bound<'_, PyAny>) -> PyResult<usize> {
        let target = self.vector(target, self.learner.inputs(), "target")?;
        let f = effector_of(effector);
        guarded(|| self.learner.train_step(&target, &f, &mut self.rng))
    }

    /// `steps` training steps over the rows of `targets` in order, cycling. `steps` must be at
    /// least 1 and fit `time_budget` seconds (default 60) by the experiment crate's estimate,
    /// as on the command line. Training stops at the first step whose effector fails (its
    /// exception is raised) or, within about 50 ms, at Ctrl-C (`KeyboardInterrupt`); the steps
    /// done before it are kept, the failing step learns nothing (`step` tells how many were
    /// done).
    #[pyo3(signature = (targets, rows, effector, steps, time_budget = None))]
    fn train(
        &mut self,
        targets: &[u8],
        rows: usize,
        effector: &Bound<'_, PyAny>,
        steps: usize,
        time_budget: Option<f64>,
    ) -> PyResult<()> {
        let n = self.learner.inputs();
        let seconds = budget(time_budget)?;
        check_steps(&self.params.network, n, self.learner.joints(), steps, seconds)?;
        let targets = floats(targets, rows, n, "targets")?;
        if rows == 0 {
            return Err(PyValueError::new_err("targets: no rows"));
        }
        let f = effector_of(effector);
        guarded(|| {
            let mut signals = Signals::new();
            for t in 0..steps {
                signals.poll()?;
                self.learner.train_step(&targets[(t % rows) * n..][..n], &f, &mut self.rng)?;
            }
            Ok(())
        })
    }

    /// The winning leaf and the gross move (12.8) for a target signal.
    fn gross_move(&self, target: &[u8]) -> PyResult<(usize, Vec<f64>)> {
        let target = self.vector(target, self.learner.inputs(), "target")?;
        guarded(|| Ok(self.learner.gross(&target)))
    }

    /// The corrective move (12.9) of `leaf`: `gain A (target - observed)`.
    fn correction(&self, leaf: usize, target: &[u8], observed: &[u8], gain: f64) -> PyResult<Vec<f64>> {
        let n = self.learner.inputs();
        let (u, v) = (self.vector(target, n, "target")?, self.vector(observed, n, "observed")?);
        if !gain.is_finite() {
            return Err(PyValueError::new_err(format!("gain {gain} is not finite")));
        }
        guarded(|| self.learner.correction(leaf, &u, &v, gain))
    }

    /// A trial without learning: the gross move and `corrections` corrective moves, each
    /// sensing the effector (at most 1000, as in an experiment's tests). Returns the leaf, the
    /// gross move's and the last joint angles.
    #[pyo3(signature = (target, effector, corrections = 1))]
    fn trial(
        &mut self,
        target: &[u8],
        effector: &Bound<'_, PyAny>,
        corrections: usize,
    ) -> PyResult<(usize, Vec<f64>, Vec<f64>)> {
        check_corrections(corrections)?;
        let target = self.vector(target, self.learner.inputs(), "target")?;
        let f = effector_of(effector);
        guarded(|| self.learner.trial(&target, &f, corrections, &mut self.rng))
    }

    /// Writes the controller (params, learner, generator) as JSON: `load` resumes exactly.
    fn save(&self, path: &str) -> PyResult<()> {
        let saved = Saved {
            format_version: SAVED_VERSION,
            inputs: self.learner.inputs(),
            joints: self.learner.joints(),
            params: self.params.clone(),
            learner: self.learner.state(),
            rng: RngState::capture(&self.rng),
        };
        let text = serde_json::to_string(&saved).map_err(|e| PyValueError::new_err(e.to_string()))?;
        std::fs::write(path, text).map_err(|e| os_error(path, &e))
    }

    /// A controller saved by `save`. A file that is missing or not a regular file is an
    /// `OSError`; one that is truncated, not a saved controller, or of a controller estimated
    /// above 8 GiB (refused before its network is allocated) is a `ValueError`.
    #[staticmethod]
    fn load(py: Python<'_>, path: &str) -> PyResult<Self> {
        guarded(|| {
            let text = read_text(path)?;
            let size: SavedSize = parse(&text, "json", path)?;
            check_size(&size.learner.som.spec, 0.0, path)?;
            let saved: Saved = parse(&text, "json", path)?;
            drop(text);
            if saved.format_version != SAVED_VERSION {
                return Err(PyValueError::new_err(format!(
                    "{path}: format_version {} is not the supported {SAVED_VERSION}",
                    saved.format_version
                )));
            }
            let mut rng = saved.rng.restore();
            let learner = build_any(
                saved.inputs,
                saved.joints,
                saved.params.clone(),
                &[],
                Some(saved.learner),
                &mut rng,
            )
            .map_err(|e| PyValueError::new_err(format!("{path}: {}", e.value(py))))?;
            Ok(Self { learner, params: saved.params, rng })
        })
    }
}
