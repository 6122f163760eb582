//! What a controller acts on: a plant turns the caller's target into a signal and joint angles
//! into the signal of its end effector, as the plant's own sensors see them.

use nalgebra::{DefaultAllocator, Dim, OVector};
use rand::Rng;

use crate::Dims;

/// A sensed plant: `I` the signal dimension, `O` the number of joints (or motor commands),
/// each a nalgebra dimension: `Const<N>` (`U8`, `U5`) when fixed at compile time, `Dyn` when
/// chosen at run time (then every signal a plant returns must have the length the learner's
/// config was checked for; see [`crate::ControllerParams::check`]).
///
/// The learner sees only the plant's signals: it never learns the plant's geometry, and its
/// targets are the caller's own type ([`Plant::Target`]: a cylinder, a point, a colour). A
/// signal that cannot be sensed is a [`Plant::Error`]; the learner then skips the trial.
///
/// ```
/// use local_linear_map::Plant;
/// use nalgebra::{SVector, U2};
///
/// /// A linear plant `v = M phi`, its targets given as signals already.
/// struct Linear(nalgebra::SMatrix<f64, 2, 2>);
///
/// impl Plant<U2, U2> for Linear {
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
pub trait Plant<I: Dim, O: Dim>
where
    DefaultAllocator: Dims<I, O>,
{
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
    ) -> Result<OVector<f64, I>, Self::Error>;

    /// The signal of the end effector in posture `joints` (`v~`). `rng` serves sensor noise.
    ///
    /// # Errors
    /// If the end effector cannot be sensed.
    fn effector_signal<R: Rng + ?Sized>(
        &self,
        joints: &OVector<f64, O>,
        rng: &mut R,
    ) -> Result<OVector<f64, I>, Self::Error>;

    /// Writes over a commanded posture the posture the plant executes for it (a plant with
    /// joint limits clamps to them) and returns whether anything changed. The learner moves and
    /// learns by the executed posture, what the arm did rather than what it was told, and so
    /// keeps its outputs where the arm can go: a learner that is not told drifts past the
    /// limits, where its moves change nothing. By default every posture is executed as
    /// commanded.
    fn execute(&self, joints: &mut OVector<f64, O>) -> bool {
        let _ = joints;
        false
    }

    /// The signal of the target that posture `joints`, in which the effector was sensed as
    /// `effector`, reaches exactly, if the plant takes it for one (for learning from what a
    /// move reached: `ControllerParams::hindsight`). `None` by default: no such target.
    fn reached_target(
        &self,
        joints: &OVector<f64, O>,
        effector: &OVector<f64, I>,
    ) -> Option<OVector<f64, I>> {
        let _ = (joints, effector);
        None
    }
}

impl<I: Dim, O: Dim, P: Plant<I, O> + ?Sized> Plant<I, O> for &P
where
    DefaultAllocator: Dims<I, O>,
{
    type Target = P::Target;
    type Error = P::Error;

    fn target_signal<R: Rng + ?Sized>(
        &self,
        target: &Self::Target,
        rng: &mut R,
    ) -> Result<OVector<f64, I>, Self::Error> {
        (**self).target_signal(target, rng)
    }

    fn effector_signal<R: Rng + ?Sized>(
        &self,
        joints: &OVector<f64, O>,
        rng: &mut R,
    ) -> Result<OVector<f64, I>, Self::Error> {
        (**self).effector_signal(joints, rng)
    }

    fn execute(&self, joints: &mut OVector<f64, O>) -> bool {
        (**self).execute(joints)
    }

    fn reached_target(
        &self,
        joints: &OVector<f64, O>,
        effector: &OVector<f64, I>,
    ) -> Option<OVector<f64, I>> {
        (**self).reached_target(joints, effector)
    }
}
