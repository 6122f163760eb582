//! What a controller acts on: a plant turns the caller's target into a signal and joint angles
//! into the signal of its end effector, as the plant's own sensors see them.

use nalgebra::SVector;
use rand::Rng;

/// A sensed plant: `IN` the signal dimension, `OUT` the number of joints (or motor commands).
///
/// The learner sees only the plant's signals: it never learns the plant's geometry, and its
/// targets are the caller's own type ([`Plant::Target`]: a cylinder, a point, a colour). A
/// signal that cannot be sensed is a [`Plant::Error`]; the learner then skips the trial.
///
/// ```
/// use local_linear_map::Plant;
/// use nalgebra::SVector;
///
/// /// A linear plant `v = M phi`, its targets given as signals already.
/// struct Linear(nalgebra::SMatrix<f64, 2, 2>);
///
/// impl Plant<2, 2> for Linear {
///     type Target = SVector<f64, 2>;
///     type Error = std::convert::Infallible;
///     fn target_signal<R: rand::Rng + ?Sized>(&self, t: &Self::Target, _: &mut R) -> Result<SVector<f64, 2>, Self::Error> {
///         Ok(*t)
///     }
///     fn effector_signal<R: rand::Rng + ?Sized>(&self, phi: &SVector<f64, 2>, _: &mut R) -> Result<SVector<f64, 2>, Self::Error> {
///         Ok(self.0 * phi)
///     }
/// }
/// ```
pub trait Plant<const IN: usize, const OUT: usize> {
    /// What the plant is asked to reach.
    type Target;
    /// Why a signal could not be sensed.
    type Error;

    /// The signal of a target (`u~` of eq. 12.8). `rng` serves sensor noise.
    ///
    /// # Errors
    /// If the target cannot be sensed.
    fn target_signal<R: Rng + ?Sized>(
        &self,
        target: &Self::Target,
        rng: &mut R,
    ) -> Result<SVector<f64, IN>, Self::Error>;

    /// The signal of the end effector in posture `joints` (`v~`). `rng` serves sensor noise.
    ///
    /// # Errors
    /// If the end effector cannot be sensed.
    fn effector_signal<R: Rng + ?Sized>(
        &self,
        joints: &SVector<f64, OUT>,
        rng: &mut R,
    ) -> Result<SVector<f64, IN>, Self::Error>;
}

impl<const IN: usize, const OUT: usize, P: Plant<IN, OUT> + ?Sized> Plant<IN, OUT> for &P {
    type Target = P::Target;
    type Error = P::Error;

    fn target_signal<R: Rng + ?Sized>(
        &self,
        target: &Self::Target,
        rng: &mut R,
    ) -> Result<SVector<f64, IN>, Self::Error> {
        (**self).target_signal(target, rng)
    }

    fn effector_signal<R: Rng + ?Sized>(
        &self,
        joints: &SVector<f64, OUT>,
        rng: &mut R,
    ) -> Result<SVector<f64, IN>, Self::Error> {
        (**self).effector_signal(joints, rng)
    }
}
