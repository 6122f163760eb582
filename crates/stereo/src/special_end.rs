//! Which end of a bar is "special": the rule that fixes the sign of a cylinder's orientation
//! signal. The book's rule (larger image `y` in camera 2) and a learned linear score on image
//! features, fitted by ridge logistic regression from observations in which the ends are told
//! apart (the gripper's two lights).

use nalgebra::{SMatrix, SVector, Vector4};
use serde::{Deserialize, Serialize};

/// Number of image features of a bar for the learned rule: see [`EndScore::features`].
pub const END_FEATURES: usize = 20;

/// The feature vector of a bar for the learned rule.
pub type EndFeatures = SVector<f64, END_FEATURES>;

/// How the special end of a cylinder is chosen (both ends look alike to the cameras).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub enum EndRule {
    /// The book's rule: the end with the larger image `y` in camera 2 (ties: larger `x` in
    /// camera 2, then larger `y`, then larger `x` in camera 1).
    #[default]
    Book,
    /// A learned rule: the end order whose [`EndScore`] is positive.
    Score(EndScore),
}

impl EndRule {
    /// `+1` if the bar's image vectors `diff` (end A minus end B, both cameras, any positive
    /// scale) point to the special end, `-1` if they point away from it; `position` is the
    /// bar centre's image points.
    #[must_use]
    pub fn sign(&self, position: &Vector4<f64>, diff: &Vector4<f64>) -> f64 {
        match self {
            Self::Book => {
                // Order of comparison: camera-2 y, camera-2 x, camera-1 y, camera-1 x.
                let key = [diff[3], diff[2], diff[1], diff[0]];
                key.iter().find(|&&v| v != 0.0).map_or(1.0, |&v| v.signum())
            }
            Self::Score(score) => {
                if score.score(position, diff) >= 0.0 {
                    1.0
                } else {
                    -1.0
                }
            }
        }
    }
}

/// A linear score `W . F` on the image features `F` of a bar ([`EndScore::features`]): the
/// end order with a positive score is the special one. `F` is odd in the bar direction, so
/// exactly one of the two orders scores positive (unless the score is 0, where A is taken).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EndScore {
    /// The weights `W`, in the units of the unscaled features.
    weights: [f64; END_FEATURES],
}

/// Why a score could not be fitted.
#[derive(Clone, Debug, PartialEq)]
pub enum FitError {
    /// Fewer than [`MIN_FIT_SAMPLES`] observations were given.
    TooFewSamples {
        /// How many.
        samples: usize,
    },
    /// A feature is not finite, or zero in every observation (it carries no information and
    /// cannot be scaled).
    DegenerateFeature {
        /// Index of the feature in [`EndScore::features`].
        feature: usize,
    },
    /// The Newton iteration produced a value that is not finite.
    NotFinite,
}

impl std::fmt::Display for FitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TooFewSamples { samples } => {
                write!(f, "{samples} observations; the fit needs at least {MIN_FIT_SAMPLES}")
            }
            Self::DegenerateFeature { feature } => {
                write!(f, "image feature {feature} is zero or not finite in every observation")
            }
            Self::NotFinite => write!(f, "the fit diverged"),
        }
    }
}

impl std::error::Error for FitError {}

/// The fewest observations [`EndScore::fit`] accepts (its 20 weights need several times as
/// many).
pub const MIN_FIT_SAMPLES: usize = 40;

/// Settings of the ridge logistic regression.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitSettings {
    /// Ridge penalty `lambda` on the weights of the RMS-scaled features, added to the mean
    /// logistic loss (a penalty on the summed loss is `lambda` times the number of samples).
    pub lambda: f64,
    /// Most Newton steps.
    pub newton_steps: usize,
}

impl Default for FitSettings {
    /// `lambda = 1e-6`, up to 30 Newton steps. (For the gripper's calibration, 5000
    /// observations: 1e-4 leaves 0.9 % of axes on the wrong end, 1e-6 0.6 %; below, no gain.)
    fn default() -> Self {
        Self { lambda: 1e-6, newton_steps: 30 }
    }
}

impl EndScore {
    /// A score with the given weights.
    #[must_use]
    pub const fn new(weights: [f64; END_FEATURES]) -> Self {
        Self { weights }
    }

    /// The weights.
    #[must_use]
    pub const fn weights(&self) -> &[f64; END_FEATURES] {
        &self.weights
    }

    /// The image features of a bar: `F = [b1, b2, b1 (x) u, b2 (x) u]`, `b_k` the bar's
    /// image vector in camera `k` (the two components of `diff` for that camera), `u` the
    /// centre's image points, `b_k (x) u` the 8 products `b_k[i] u[j]`. Linear (so odd) in
    /// `diff`.
    #[must_use]
    pub fn features(position: &Vector4<f64>, diff: &Vector4<f64>) -> EndFeatures {
        let mut f = EndFeatures::zeros();
        let b = diff;
        f.fixed_rows_mut::<4>(0).copy_from(b);
        for k in 0..2 {
            for i in 0..2 {
                for j in 0..4 {
                    f[4 + 8 * k + 4 * i + j] = b[2 * k + i] * position[j];
                }
            }
        }
        f
    }

    /// The score `W . F` of a bar.
    #[must_use]
    pub fn score(&self, position: &Vector4<f64>, diff: &Vector4<f64>) -> f64 {
        Self::features(position, diff).iter().zip(&self.weights).map(|(f, w)| f * w).sum()
    }

    /// Fits a score to observations `(position, diff)` in which `diff` points to the end that
    /// is to be special: ridge logistic regression with every label positive (the features
    /// are odd, so each observation also stands for its mirror with a negative label), the
    /// features scaled by their RMS, penalty and Newton steps as `settings` say; each step is
    /// damped by backtracking so that the loss never rises.
    ///
    /// # Errors
    /// Too few observations, a feature that is zero or not finite throughout, or a diverging
    /// fit.
    pub fn fit(samples: &[(Vector4<f64>, Vector4<f64>)], settings: &FitSettings) -> Result<Self, FitError> {
        if samples.len() < MIN_FIT_SAMPLES {
            return Err(FitError::TooFewSamples { samples: samples.len() });
        }
        let n = samples.len() as f64;
        let mut rms = EndFeatures::zeros();
        for (p, d) in samples {
            rms += Self::features(p, d).map(|v| v * v);
        }
        let rms = rms.map(|v| (v / n).sqrt());
        if let Some(feature) = rms.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(FitError::DegenerateFeature { feature });
        }
        let scaled: Vec<EndFeatures> =
            samples.iter().map(|(p, d)| Self::features(p, d).component_div(&rms)).collect();
        let lambda = settings.lambda;
        let loss = |w: &EndFeatures| {
            scaled.iter().map(|f| softplus(-w.dot(f))).sum::<f64>() / n + lambda * w.norm_squared()
        };
        let mut w = EndFeatures::zeros();
        let mut current = loss(&w);
        for _ in 0..settings.newton_steps {
            let mut gradient = 2.0 * lambda * w;
            let mut hessian = SMatrix::<f64, END_FEATURES, END_FEATURES>::identity() * (2.0 * lambda);
            for f in &scaled {
                let s = w.dot(f);
                // d/ds log(1 + e^-s) = -sigma(-s); second derivative sigma(s) sigma(-s).
                let p = sigmoid(-s);
                gradient -= (p / n) * f;
                hessian.syger(p * (1.0 - p) / n, f, f, 1.0);
            }
            let Some(cholesky) = hessian.cholesky() else {
                return Err(FitError::NotFinite);
            };
            let step = cholesky.solve(&gradient);
            let mut t = 1.0;
            let mut next = w - step;
            let mut next_loss = loss(&next);
            while next_loss > current && t > 1e-8 {
                t *= 0.5;
                next = w - t * step;
                next_loss = loss(&next);
            }
            if !next_loss.is_finite() {
                return Err(FitError::NotFinite);
            }
            let converged = current - next_loss <= 1e-12 * current.max(1e-300);
            w = next;
            current = next_loss;
            if converged {
                break;
            }
        }
        let weights = w.component_div(&rms);
        if !weights.iter().all(|v| v.is_finite()) {
            return Err(FitError::NotFinite);
        }
        Ok(Self { weights: weights.into() })
    }
}

/// `log(1 + e^x)` without overflow.
fn softplus(x: f64) -> f64 {
    if x > 30.0 { x } else { x.exp().ln_1p() }
}

/// `1 / (1 + e^-x)`.
fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_book_rule_makes_camera_2_y_positive() {
        let p = Vector4::zeros();
        assert_eq!(EndRule::Book.sign(&p, &Vector4::new(0.3, 0.1, 0.2, -0.4)), -1.0);
        assert_eq!(EndRule::Book.sign(&p, &Vector4::new(0.3, 0.1, -0.2, 0.4)), 1.0);
        // Ties fall to camera-2 x.
        assert_eq!(EndRule::Book.sign(&p, &Vector4::new(0.3, 0.1, -0.2, 0.0)), -1.0);
    }

    #[test]
    fn features_are_odd_in_the_bar() {
        let p = Vector4::new(0.1, -0.2, 0.3, 0.05);
        let d = Vector4::new(0.4, -0.1, 0.2, 0.7);
        assert_eq!(EndScore::features(&p, &(-d)), -EndScore::features(&p, &d));
        let s = EndScore::new(std::array::from_fn(|i| (i as f64).sin()));
        assert!((s.score(&p, &d) + s.score(&p, &(-d))).abs() < 1e-15);
    }

    #[test]
    fn a_fit_recovers_a_linear_rule() {
        // Bars whose special end is the one with b1.x + u[1] b2.y > 0: a rule the features
        // can express exactly.
        let mut samples = Vec::new();
        let mut k = 0u32;
        while samples.len() < 2000 {
            k += 1;
            let r = |m: u32| ((f64::from(k * m) * 0.618_034).fract() - 0.5) * 2.0;
            let p = Vector4::new(r(3), r(5), r(7), r(11));
            let d = Vector4::new(r(13), r(17), r(19), r(23));
            let truth = d[0] + p[1] * d[3];
            samples.push((p, if truth >= 0.0 { d } else { -d }));
        }
        let score = EndScore::fit(&samples, &FitSettings::default()).unwrap();
        let agree = samples.iter().filter(|(p, d)| score.score(p, d) > 0.0).count();
        assert!(agree as f64 / samples.len() as f64 > 0.98, "{agree} of {}", samples.len());
    }

    #[test]
    fn degenerate_input_is_refused() {
        let few = vec![(Vector4::zeros(), Vector4::x()); 10];
        assert_eq!(
            EndScore::fit(&few, &FitSettings::default()),
            Err(FitError::TooFewSamples { samples: 10 })
        );
        let flat = vec![(Vector4::zeros(), Vector4::x()); 100];
        assert!(matches!(
            EndScore::fit(&flat, &FitSettings::default()),
            Err(FitError::DegenerateFeature { feature: 1 })
        ));
    }
}
