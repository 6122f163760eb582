//! `Controller`: local linear maps on a nested map (`local_linear_map::Learner`), learning a plant
//! that lives in Python: the caller's `effector(joints) -> signal` function, with targets given
//! as signals. The learner's dimensions are types in Rust; here they are chosen at run time from
//! the list in [`dimensions!`].

use local_linear_map::nalgebra::SVector;
use local_linear_map::{ControllerConfig, ControllerParams, Learner, LearnerState, Plant, TrialError};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use experiment::RngState;

use crate::{floats, guarded, parse};

/// The (signal dimension, joints) pairs a controller may have, each one compiled.
macro_rules! dimensions {
    ($apply:ident) => {
        $apply!((1, 1), (2, 1), (1, 2), (2, 2), (2, 3), (3, 2), (3, 3), (3, 4), (4, 2), (4, 3), (4, 4), (4, 5),
            (5, 5), (6, 3), (6, 4), (6, 6), (8, 5), (8, 6))
    };
}

/// The caller's effector: joint angles in, the effector's signal out.
type Effector<'a> = &'a dyn Fn(&[f64]) -> PyResult<Vec<f64>>;

/// A plant whose targets are signals already and whose effector is sensed by Python code.
struct PythonPlant<'a> {
    effector: Effector<'a>,
}

impl<const IN: usize, const OUT: usize> Plant<IN, OUT> for PythonPlant<'_> {
    type Target = SVector<f64, IN>;
    type Error = PyErr;

    fn target_signal<R: Rng + ?Sized>(&self, t: &Self::Target, _: &mut R) -> PyResult<SVector<f64, IN>> {
        Ok(*t)
    }

    fn effector_signal<R: Rng + ?Sized>(&self, joints: &SVector<f64, OUT>, _: &mut R) -> PyResult<SVector<f64, IN>> {
        let v = (self.effector)(joints.as_slice())?;
        if v.len() != IN {
            return Err(PyValueError::new_err(format!("effector returned {} values, the signal has {IN}", v.len())));
        }
        Ok(SVector::from_column_slice(&v))
    }
}

/// A trial error as a Python exception: the plant's own exception passes through.
fn trial_error(e: TrialError<PyErr>) -> PyErr {
    match e {
        TrialError::TargetUnseen(e) | TrialError::EffectorUnseen(e) => e,
        TrialError::NotFinite => PyValueError::new_err("a signal or output is not finite"),
    }
}

/// What a controller does, whatever its dimensions; vectors as slices checked to fit.
trait Dyn: Send {
    fn inputs(&self) -> usize;
    fn joints(&self) -> usize;
    fn step(&self) -> usize;
    fn leaves(&self) -> usize;
    fn train_step(&mut self, target: &[f64], effector: Effector<'_>, rng: &mut ChaCha8Rng) -> PyResult<usize>;
    fn gross(&self, target: &[f64]) -> (usize, Vec<f64>);
    fn correction(&self, leaf: usize, target: &[f64], observed: &[f64], gain: f64) -> PyResult<Vec<f64>>;
    fn trial(
        &self,
        target: &[f64],
        effector: Effector<'_>,
        corrections: usize,
        rng: &mut ChaCha8Rng,
    ) -> PyResult<(usize, Vec<f64>, Vec<f64>)>;
    fn state(&self) -> LearnerState;
}

impl<const IN: usize, const OUT: usize> Dyn for Learner<IN, OUT> {
    fn inputs(&self) -> usize {
        IN
    }
    fn joints(&self) -> usize {
        OUT
    }
    fn step(&self) -> usize {
        Learner::step(self)
    }
    fn leaves(&self) -> usize {
        self.som().leaf_count()
    }
    fn train_step(&mut self, target: &[f64], effector: Effector<'_>, rng: &mut ChaCha8Rng) -> PyResult<usize> {
        let plant = PythonPlant { effector };
        Learner::train_step(self, &plant, &SVector::<f64, IN>::from_column_slice(target), rng).map_err(trial_error)
    }
    fn gross(&self, target: &[f64]) -> (usize, Vec<f64>) {
        let (leaf, phi) = Learner::gross(self, &SVector::<f64, IN>::from_column_slice(target));
        (leaf, phi.as_slice().to_vec())
    }
    fn correction(&self, leaf: usize, target: &[f64], observed: &[f64], gain: f64) -> PyResult<Vec<f64>> {
        if leaf >= self.leaves() {
            return Err(PyValueError::new_err(format!("leaf {leaf}: the map has {} leaves", self.leaves())));
        }
        let (u, v) = (SVector::<f64, IN>::from_column_slice(target), SVector::<f64, IN>::from_column_slice(observed));
        Ok(self.maps().correction(leaf, &u, &v, gain).as_slice().to_vec())
    }
    fn trial(
        &self,
        target: &[f64],
        effector: Effector<'_>,
        corrections: usize,
        rng: &mut ChaCha8Rng,
    ) -> PyResult<(usize, Vec<f64>, Vec<f64>)> {
        let plant = PythonPlant { effector };
        let t = Learner::trial(self, &plant, &SVector::<f64, IN>::from_column_slice(target), corrections, rng)
            .map_err(trial_error)?;
        Ok((t.leaf, t.gross.as_slice().to_vec(), t.last.as_slice().to_vec()))
    }
    fn state(&self) -> LearnerState {
        Learner::state(self)
    }
}

/// A checked config of the given dimensions, and from it a new learner or one from a state.
fn build<const IN: usize, const OUT: usize>(
    params: ControllerParams,
    samples: &[f64],
    state: Option<LearnerState>,
    rng: &mut ChaCha8Rng,
) -> PyResult<Box<dyn Dyn>> {
    let config: ControllerConfig<IN, OUT> = params.check().map_err(|e| PyValueError::new_err(format!("params: {e}")))?;
    let learner = match state {
        Some(state) => Learner::from_state(&config, state).map_err(|e| PyValueError::new_err(e.to_string()))?,
        None => {
            let rows = samples.len() / IN;
            let plant = PythonPlant { effector: &|_| Ok(Vec::new()) };
            let draw = |rng: &mut ChaCha8Rng| {
                SVector::<f64, IN>::from_column_slice(&samples[rng.random_range(0..rows) * IN..][..IN])
            };
            Learner::new(&config, &plant, draw, rng).map_err(|e| PyValueError::new_err(e.to_string()))?
        }
    };
    Ok(Box::new(learner))
}

/// One of the compiled dimensions, or `None`.
fn build_any(
    inputs: usize,
    joints: usize,
    params: ControllerParams,
    samples: &[f64],
    state: Option<LearnerState>,
    rng: &mut ChaCha8Rng,
) -> Option<PyResult<Box<dyn Dyn>>> {
    macro_rules! arms {
        ($(($i:literal, $o:literal)),*) => {
            match (inputs, joints) {
                $(($i, $o) => Some(build::<$i, $o>(params, samples, state, rng)),)*
                _ => None,
            }
        };
    }
    dimensions!(arms)
}

/// The (inputs, joints) pairs a `Controller` may have.
#[pyfunction]
pub fn controller_dimensions() -> Vec<(usize, usize)> {
    macro_rules! list {
        ($(($i:literal, $o:literal)),*) => { vec![$(($i, $o)),*] };
    }
    dimensions!(list)
}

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

/// The version of the controller files this module writes and reads.
const SAVED_VERSION: u32 = 1;

/// Local linear maps on a nested map, learning the caller's plant from its own moves.
#[pyclass(module = "visuomotor._core")]
pub struct Controller {
    learner: Box<dyn Dyn>,
    params: ControllerParams,
    rng: ChaCha8Rng,
}

impl Controller {
    fn vector(&self, bytes: &[u8], n: usize, what: &str) -> PyResult<Vec<f64>> {
        floats(bytes, 1, n, what)
    }
}

/// The caller's effector as a Rust function: it is called with a list of joint angles and
/// returns the signal's values.
fn effector_of<'py>(f: &'py Bound<'py, PyAny>) -> impl Fn(&[f64]) -> PyResult<Vec<f64>> + 'py {
    move |joints: &[f64]| f.call1((joints.to_vec(),))?.extract::<Vec<f64>>()
}

#[pymethods]
impl Controller {
    /// A controller of `inputs` signal dimensions and `joints` joints from `ControllerParams` as
    /// JSON or RON text; levels initialised from samples draw rows of `samples` (float64 bytes
    /// of a `(rows, inputs)` array).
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
            let params: ControllerParams = parse(params, format, "params")?;
            let samples = floats(samples, rows, inputs, "samples")?;
            if rows == 0 && params.network.levels.iter().any(|l| l.init == local_linear_map::LevelInit::Samples) {
                return Err(PyValueError::new_err("samples: a level starts from samples, and none are given"));
            }
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let learner = build_any(inputs, joints, params.clone(), &samples, None, &mut rng).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "({inputs} inputs, {joints} joints): not among the compiled dimensions {:?}",
                    controller_dimensions()
                ))
            })??;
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

    /// Training steps taken.
    #[getter]
    fn step(&self) -> usize {
        self.learner.step()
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

    /// `steps` training steps over the rows of `targets` in order, cycling.
    fn train(
        &mut self,
        targets: &[u8],
        rows: usize,
        effector: &Bound<'_, PyAny>,
        steps: usize,
    ) -> PyResult<()> {
        let n = self.learner.inputs();
        let targets = floats(targets, rows, n, "targets")?;
        if rows == 0 && steps > 0 {
            return Err(PyValueError::new_err("targets: no rows"));
        }
        let f = effector_of(effector);
        guarded(|| {
            for t in 0..steps {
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
    /// sensing the effector. Returns the leaf, the gross move's and the last joint angles.
    #[pyo3(signature = (target, effector, corrections = 1))]
    fn trial(
        &mut self,
        target: &[u8],
        effector: &Bound<'_, PyAny>,
        corrections: usize,
    ) -> PyResult<(usize, Vec<f64>, Vec<f64>)> {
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
        std::fs::write(path, text).map_err(|e| PyOSError::new_err(format!("{path}: {e}")))
    }

    /// A controller saved by `save`.
    #[staticmethod]
    fn load(path: &str) -> PyResult<Self> {
        guarded(|| {
            let text = std::fs::read_to_string(path).map_err(|e| PyOSError::new_err(format!("{path}: {e}")))?;
            let saved: Saved = parse(&text, "json", path)?;
            if saved.format_version != SAVED_VERSION {
                return Err(PyValueError::new_err(format!(
                    "{path}: format_version {} is not the supported {SAVED_VERSION}",
                    saved.format_version
                )));
            }
            let mut rng = saved.rng.restore();
            let learner =
                build_any(saved.inputs, saved.joints, saved.params.clone(), &[], Some(saved.learner), &mut rng)
                    .ok_or_else(|| PyValueError::new_err(format!("{path}: dimensions not compiled")))?
                    .map_err(|e| PyValueError::new_err(format!("{path}: {e}")))?;
            Ok(Self { learner, params: saved.params, rng })
        })
    }
}
