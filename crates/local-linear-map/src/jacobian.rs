//! The plant's own signal Jacobian by central differences: what a leaf's matrix `A` should
//! invert, for judging a learned map.

use nalgebra::{SMatrix, SVector};
use rand::Rng;

use crate::Plant;

/// The Jacobian `J = d v~ / d phi` of the plant's effector signal at posture `phi`, by central
/// differences of step `h` in every joint (an `IN x OUT` matrix). A perfect local linear map
/// has `A J = I`. For a plant with sensor noise the differences measure the noise too: give a
/// noise-free plant.
///
/// # Errors
/// If the effector cannot be sensed at one of the `2 OUT` postures.
pub fn signal_jacobian<const IN: usize, const OUT: usize, P: Plant<IN, OUT>, R: Rng + ?Sized>(
    plant: &P,
    phi: &SVector<f64, OUT>,
    h: f64,
    rng: &mut R,
) -> Result<SMatrix<f64, IN, OUT>, P::Error> {
    let mut j = SMatrix::<f64, IN, OUT>::zeros();
    for k in 0..OUT {
        let mut step = SVector::<f64, OUT>::zeros();
        step[k] = h;
        let plus = plant.effector_signal(&(phi + step), rng)?;
        let minus = plant.effector_signal(&(phi - step), rng)?;
        j.set_column(k, &((plus - minus) / (2.0 * h)));
    }
    Ok(j)
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Linear(SMatrix<f64, 3, 2>);

    impl Plant<3, 2> for Linear {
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
