//! The special-end rule of a run: the book's, or one learned in the calibration phase before
//! training (deterministic for the run's seed, so a resumed run learns the same rule), and its
//! agreement with the arm's branch.

use grasp::{Calibration, EndRule, SpecialEnd};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

use crate::{Experiment, RunError};

/// The special-end rule of a run: the calibration that learned it, if any, and its agreement
/// with the arm's branch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpecialEndReport {
    /// The rule.
    pub rule: EndRule,
    /// The calibration phase, for a learned rule.
    pub calibration: Option<Calibration>,
    /// Share of [`AGREEMENT_AXES`] random cylinders on which the rule picks the end that the
    /// arm's branch shows, `(2r + z).e > 0`.
    pub agreement_with_branch: f64,
    /// The same for the book's rule, for comparison.
    pub book_agreement_with_branch: f64,
}

/// Random cylinders over which a rule's agreement with the branch is measured.
pub const AGREEMENT_AXES: usize = 100_000;

/// Seed stream of the calibration phase (the training cylinders use stream 0 of the run's seed).
const CALIBRATION_STREAM: u64 = 0x5e;

/// Seed stream of the agreement measure.
const AGREEMENT_STREAM: u64 = 0xa9;

/// The special-end rule an experiment asks for: the book's, or one learned by the calibration
/// phase (deterministic for the run's seed, so a resumed run learns the same rule), with its
/// agreement with the branch.
///
/// # Errors
/// If the calibration fails.
pub fn special_end(experiment: &Experiment) -> Result<SpecialEndReport, RunError> {
    let (rule, calibration) = special_end_rule(experiment)?;
    Ok(with_agreements(experiment, rule, calibration))
}

/// The rule of [`special_end`] and its calibration, without the agreements.
pub(crate) fn special_end_rule(experiment: &Experiment) -> Result<(EndRule, Option<Calibration>), RunError> {
    let config = experiment.config();
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    rng.set_stream(CALIBRATION_STREAM);
    Ok(match config.learner.special_end {
        SpecialEnd::Book => (EndRule::Book, None),
        SpecialEnd::Learned { postures } => {
            let c = grasp::calibrate(experiment.world(), postures, &mut rng)
                .map_err(|e| RunError::Calibration(e.to_string()))?;
            (c.rule, Some(c))
        }
    })
}

/// [`special_end`] of a rule already learned: its agreement with the branch and the book's,
/// measured on the same random cylinders.
pub(crate) fn with_agreements(
    experiment: &Experiment,
    rule: EndRule,
    calibration: Option<Calibration>,
) -> SpecialEndReport {
    let mut rng = ChaCha8Rng::seed_from_u64(experiment.config().evaluation.seed);
    rng.set_stream(AGREEMENT_STREAM);
    let [agreement_with_branch, book_agreement_with_branch] =
        grasp::branch_agreements(experiment.world(), [&rule, &EndRule::Book], AGREEMENT_AXES, &mut rng);
    SpecialEndReport { rule, calibration, agreement_with_branch, book_agreement_with_branch }
}
