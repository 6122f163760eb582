//! The plant's own signal Jacobian by central differences: what a leaf's matrix `A` should
//! invert, for judging a learned map.

use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1};
use rand::Rng;

use crate::{Dims, Plant};

/// The Jacobian `J = d v~ / d phi` of the plant's effector signal at posture `phi`, by central
/// differences of step `h` in every joint (an `I x O` matrix). A perfect local linear map
/// has `A J = I`. For a plant with sensor noise the differences measure the noise too: give a
/// noise-free plant.
///
/// # Errors
/// If the effector cannot be sensed at one of the `2 O` postures.
///
/// # Panics
/// If the plant's signals are not all of one length (of `I`'s, for `Const`).
pub fn signal_jacobian<I: Dim, O: Dim, P: Plant<I, O>, R: Rng + ?Sized>(
    plant: &P,
    phi: &OVector<f64, O>,
    h: f64,
    rng: &mut R,
) -> Result<OMatrix<f64, I, O>, P::Error>
where
    DefaultAllocator: Dims<I, O>,
{
    let joints = phi.shape_generic().0;
    let mut j: Option<OMatrix<f64, I, O>> = None;
    for k in 0..joints.value() {
        let mut step = OVector::<f64, O>::zeros_generic(joints, U1);
        step[k] = h;
        let plus = plant.effector_signal(&(phi + &step), rng)?;
        let minus = plant.effector_signal(&(phi - &step), rng)?;
        let j = j.get_or_insert_with(|| OMatrix::zeros_generic(plus.shape_generic().0, joints));
        j.set_column(k, &((plus - minus) / (2.0 * h)));
    }
    // No joints: a matrix of no columns, of `I`'s rows (none for `Dyn`, which no signal tells).
    Ok(j.unwrap_or_else(|| OMatrix::zeros_generic(I::from_usize(I::try_to_usize().unwrap_or(0)), joints)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SMatrix, SVector};

    struct Linear(SMatrix<f64, 3, 2>);

    impl Plant<nalgebra::U3, nalgebra::U2> for Linear {
        type Target = ();
        type Error = std::convert::Infallible;
        fn target_signal<R: Rng + ?Sized>(&self, (): &(), _: &mut R) -> Result<SVector<f64, 3>, Self::Error> {
            Ok(SVector::zeros())
        }
        fn effector_signal<R: Rng + ?Sized>(
            &self,
            phi: &SVector<f64, 2>,
            _: &mut R,
        ) -> Result<SVector<f64, 3>, Self::Error> {
            Ok(self.0 * phi + SVector::<f64, 3>::new(phi[0] * phi[0], 0.0, 1.0))
        }
    }

    #[test]
    fn the_jacobian_of_a_known_plant() {
        let m = SMatrix::<f64, 3, 2>::new(1.0, 2.0, -0.5, 0.0, 3.0, 1.5);
        let phi = SVector::<f64, 2>::new(0.7, -0.2);
        let mut rng = <rand::rngs::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
        let j = signal_jacobian(&Linear(m), &phi, 1e-5, &mut rng).unwrap();
        let mut expected = m;
        expected[(0, 0)] += 2.0 * phi[0];
        assert!((j - expected).norm() < 1e-8, "{j} vs {expected}");
    }
}
