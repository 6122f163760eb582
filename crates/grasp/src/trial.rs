//! A test trial with its true errors: the learner's gross move and corrections (which see only
//! camera signals), measured against the cylinder in the world.

use std::cell::Cell;

use local_linear_map::{CorrectionGain, Learner, Plant};
use nalgebra::SVector;
use rand::Rng;
use stereo::ObservationError;

use crate::{Cylinder, PostureError, WorldPlant};

/// Why a trial could not be carried out.
pub type TrialError = local_linear_map::TrialError<ObservationError>;

/// A trial without learning and its true errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrialOutcome<const IN: usize, const OUT: usize> {
    /// What the learner did.
    pub trial: local_linear_map::Trial<IN, OUT>,
    /// Errors after the gross move.
    pub gross_error: PostureError,
    /// Errors after the corrective moves.
    pub error: PostureError,
}

/// A plant that also measures the error of the first posture it is asked to observe (the
/// gross move's), sharing the forward kinematics with the observation.
struct MeasureFirst<'a, P> {
    plant: &'a P,
    cylinder: &'a Cylinder,
    first: Cell<Option<PostureError>>,
}

impl<const IN: usize, const OUT: usize, P: WorldPlant<IN, OUT>> Plant<IN, OUT> for MeasureFirst<'_, P> {
    type Target = Cylinder;
    type Error = ObservationError;

    fn target_signal<R: Rng + ?Sized>(
        &self,
        target: &Cylinder,
        rng: &mut R,
    ) -> Result<SVector<f64, IN>, ObservationError> {
        self.plant.target_signal(target, rng)
    }

    fn effector_signal<R: Rng + ?Sized>(
        &self,
        joints: &SVector<f64, OUT>,
        rng: &mut R,
    ) -> Result<SVector<f64, IN>, ObservationError> {
        if self.first.get().is_some() {
            return self.plant.effector_signal(joints, rng);
        }
        let (signal, error) = self.plant.effector_signal_and_error(self.cylinder, joints, rng)?;
        self.first.set(Some(error));
        Ok(signal)
    }
}

/// A test trial of `learner` on `cylinder`, its target signal `u` already observed: the gross
/// move and `corrections` corrective moves, with the true errors after the gross move and after
/// the last correction.
///
/// # Errors
/// If the cameras cannot see the arm, or a signal is not finite.
pub fn measured_trial<const IN: usize, const OUT: usize, P: WorldPlant<IN, OUT>, R: Rng + ?Sized>(
    learner: &Learner<IN, OUT>,
    plant: &P,
    cylinder: &Cylinder,
    u: &SVector<f64, IN>,
    corrections: usize,
    rng: &mut R,
) -> Result<TrialOutcome<IN, OUT>, TrialError> {
    measured_trial_reporting(
        learner,
        plant,
        cylinder,
        u,
        corrections,
        CorrectionGain::Unit,
        &[],
        &mut [],
        rng,
    )
}

/// As [`measured_trial`], with corrective moves of step sizes `gain`, also measuring the true
/// errors after each number of corrective moves in `report` (increasing, each at least 1) into `errors` (as long as `report`): the
/// trial makes `max(corrections, last of report)` corrective moves, each observing the effector
/// anew (closed-loop feedback), and its [`TrialOutcome::error`] is the one after
/// `corrections`. Does not allocate.
///
/// # Errors
/// As [`measured_trial`].
///
/// # Panics
/// If `errors` is shorter than `report`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn measured_trial_reporting<
    const IN: usize,
    const OUT: usize,
    P: WorldPlant<IN, OUT>,
    R: Rng + ?Sized,
>(
    learner: &Learner<IN, OUT>,
    plant: &P,
    cylinder: &Cylinder,
    u: &SVector<f64, IN>,
    corrections: usize,
    gain: CorrectionGain,
    report: &[usize],
    errors: &mut [PostureError],
    rng: &mut R,
) -> Result<TrialOutcome<IN, OUT>, TrialError> {
    assert!(errors.len() >= report.len(), "one error slot per reported number of corrections");
    let measuring = MeasureFirst { plant, cylinder, first: Cell::new(None) };
    let total = report.last().copied().map_or(corrections, |k| k.max(corrections));
    let mut main = None;
    let mut next = 0;
    let trial = learner.trial_visiting(&measuring, u, total, gain, rng, |k, phi| {
        let due = next < report.len() && report[next] == k;
        if k != corrections && !due {
            return;
        }
        let error = plant.posture_error(cylinder, phi);
        if k == corrections {
            main = Some(error);
        }
        if due {
            errors[next] = error;
            next += 1;
        }
    })?;
    let gross_error = measuring.first.get().unwrap_or_else(|| plant.posture_error(cylinder, &trial.gross));
    let error = main.unwrap_or_else(|| plant.posture_error(cylinder, &trial.last));
    Ok(TrialOutcome { trial, gross_error, error })
}
