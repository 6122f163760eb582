//! The stereo rig: two cameras and the 8-D signals of a cylinder `(u, x)` and of the gripper
//! `(v, y)`.

use nalgebra::{Point3, SVector, Vector2, Vector3, Vector4};
use rand::Rng;

use crate::{Camera, CameraError, CameraSpec, EndRule, ObservationError, Orientation};

/// An 8-D visual signal: a position part (the point's image in camera 1, then camera 2) and an
/// orientation part (the bar's image vectors in camera 1 and camera 2, concatenated and
/// normalised to unit length).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// `(x1, y1, x2, y2)`: image points of the observed point in cameras 1 and 2.
    pub position: Vector4<f64>,
    /// Unit 4-vector: the concatenated image vectors of the bar in cameras 1 and 2.
    pub orientation: Vector4<f64>,
}

impl Observation {
    /// The signal as one 8-vector `(position, orientation)`, the `u~ = (u, x)` of eq. (12.8).
    #[must_use]
    pub fn to_vector(&self) -> SVector<f64, 8> {
        let mut v = SVector::<f64, 8>::zeros();
        v.fixed_rows_mut::<4>(0).copy_from(&self.position);
        v.fixed_rows_mut::<4>(4).copy_from(&self.orientation);
        v
    }
}

/// Two cameras watching the workspace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoRig {
    /// Camera 1 and camera 2.
    cameras: [Camera; 2],
}

impl Default for StereoRig {
    /// The default rig, [`StereoRig::default_specs`].
    fn default() -> Self {
        Self::from_specs(&Self::default_specs()).expect("the default cameras are valid")
    }
}

impl StereoRig {
    /// The default two cameras: both look at `(0.5, 0, 0.1)` with up `+z` and `f = 4`,
    /// without noise or pixel grid; camera 1 at `(0.5, -1.4, 0.7)` (to the side), camera 2 at
    /// `(-0.5, 0.3, 1.0)` (behind and above the shoulder).
    #[must_use]
    pub fn default_specs() -> [CameraSpec; 2] {
        let camera = |position: Point3<f64>| CameraSpec {
            position,
            orientation: Orientation::LookAt { target: Point3::new(0.5, 0.0, 0.1), up: Vector3::z() },
            focal: 4.0,
            pixel_pitch: None,
            noise_sigma: 0.0,
        };
        [camera(Point3::new(0.5, -1.4, 0.7)), camera(Point3::new(-0.5, 0.3, 1.0))]
    }

    /// A rig of two cameras.
    #[must_use]
    pub const fn new(camera1: Camera, camera2: Camera) -> Self {
        Self { cameras: [camera1, camera2] }
    }

    /// A rig from two camera descriptions.
    ///
    /// # Errors
    /// The first camera error, with the camera's index (0 or 1).
    pub fn from_specs(specs: &[CameraSpec; 2]) -> Result<Self, (usize, CameraError)> {
        let c1 = Camera::from_spec(&specs[0]).map_err(|e| (0, e))?;
        let c2 = Camera::from_spec(&specs[1]).map_err(|e| (1, e))?;
        Ok(Self::new(c1, c2))
    }

    /// The two cameras.
    #[must_use]
    pub const fn cameras(&self) -> &[Camera; 2] {
        &self.cameras
    }

    /// Whether both cameras measure exact projections.
    #[must_use]
    pub fn is_ideal(&self) -> bool {
        self.cameras.iter().all(Camera::is_ideal)
    }

    /// The exact image points of `point` in cameras 1 and 2, `(x1, y1, x2, y2)`.
    ///
    /// # Errors
    /// [`ObservationError::BehindCamera`] or [`ObservationError::NotFinite`].
    pub fn project(&self, point: &Point3<f64>) -> Result<Vector4<f64>, ObservationError> {
        let a = project_in(&self.cameras[0], 0, point)?;
        let b = project_in(&self.cameras[1], 1, point)?;
        Ok(Vector4::new(a.x, a.y, b.x, b.y))
    }

    /// The measured image points of `point` (with the cameras' noise and pixel grids).
    ///
    /// # Errors
    /// As [`StereoRig::project`].
    pub fn measure<R: Rng + ?Sized>(
        &self,
        point: &Point3<f64>,
        rng: &mut R,
    ) -> Result<Vector4<f64>, ObservationError> {
        let a = measure_in(&self.cameras[0], 0, point, rng)?;
        let b = measure_in(&self.cameras[1], 1, point, rng)?;
        Ok(Vector4::new(a.x, a.y, b.x, b.y))
    }

    /// The signal `(u, x)` of a cylinder (a bar) with the given centre, axis direction and
    /// length: `u` the image points of the centre, `x` the bar's image vectors from the other
    /// end to the "special" end, concatenated and normalised. The special end is the book's,
    /// the one with the larger image `y` in camera 2 ([`EndRule::Book`]), so the camera-2 `y`
    /// component of `x` is never negative; [`StereoRig::observe_cylinder_by`] takes any rule.
    ///
    /// Noise and pixel grids are applied to each measured point; an ideal rig draws nothing
    /// from `rng`.
    ///
    /// # Errors
    /// A point behind a camera, non-finite input, or a bar that projects to a point in both
    /// images.
    pub fn observe_cylinder<R: Rng + ?Sized>(
        &self,
        centre: &Point3<f64>,
        axis: &Vector3<f64>,
        length: f64,
        rng: &mut R,
    ) -> Result<Observation, ObservationError> {
        self.observe_cylinder_by(&EndRule::Book, centre, axis, length, rng)
    }

    /// As [`StereoRig::observe_cylinder`], with the special end chosen by `rule` from the
    /// measured images.
    ///
    /// # Errors
    /// As [`StereoRig::observe_cylinder`].
    pub fn observe_cylinder_by<R: Rng + ?Sized>(
        &self,
        rule: &EndRule,
        centre: &Point3<f64>,
        axis: &Vector3<f64>,
        length: f64,
        rng: &mut R,
    ) -> Result<Observation, ObservationError> {
        if !(length.is_finite() && axis.iter().all(|v| v.is_finite())) {
            return Err(ObservationError::NotFinite);
        }
        let half = 0.5 * length * axis.try_normalize(0.0).unwrap_or_else(Vector3::zeros);
        self.observe_bar_by(rule, centre, &(centre + half), &(centre - half), rng)
    }

    /// The signal of a bar from `end_a` to `end_b` whose position is the image of `centre`;
    /// see [`StereoRig::observe_cylinder`] for the special-end rule.
    ///
    /// # Errors
    /// As [`StereoRig::observe_cylinder`].
    pub fn observe_bar<R: Rng + ?Sized>(
        &self,
        centre: &Point3<f64>,
        end_a: &Point3<f64>,
        end_b: &Point3<f64>,
        rng: &mut R,
    ) -> Result<Observation, ObservationError> {
        self.observe_bar_by(&EndRule::Book, centre, end_a, end_b, rng)
    }

    /// As [`StereoRig::observe_bar`], with the special end chosen by `rule`.
    ///
    /// # Errors
    /// As [`StereoRig::observe_cylinder`].
    pub fn observe_bar_by<R: Rng + ?Sized>(
        &self,
        rule: &EndRule,
        centre: &Point3<f64>,
        end_a: &Point3<f64>,
        end_b: &Point3<f64>,
        rng: &mut R,
    ) -> Result<Observation, ObservationError> {
        let position = self.measure(centre, rng)?;
        let a = self.measure(end_a, rng)?;
        let b = self.measure(end_b, rng)?;
        let diff = a - b;
        Ok(Observation { position, orientation: normalise(rule.sign(&position, &diff) * diff)? })
    }

    /// The signal `(v, y)` of the gripper: `v` the image points of `point` (the gripper centre,
    /// or the point slid out in front of it), `y` the image vectors from `lights[1]` to
    /// `lights[0]` concatenated and normalised (the lights are told apart, so no special-end
    /// rule applies).
    ///
    /// # Errors
    /// As [`StereoRig::observe_cylinder`].
    pub fn observe_gripper<R: Rng + ?Sized>(
        &self,
        point: &Point3<f64>,
        lights: &[Point3<f64>; 2],
        rng: &mut R,
    ) -> Result<Observation, ObservationError> {
        let position = self.measure(point, rng)?;
        let a = self.measure(&lights[0], rng)?;
        let b = self.measure(&lights[1], rng)?;
        Ok(Observation { position, orientation: normalise(a - b)? })
    }
}

fn normalise(v: Vector4<f64>) -> Result<Vector4<f64>, ObservationError> {
    let norm = v.norm();
    if !norm.is_finite() {
        return Err(ObservationError::NotFinite);
    }
    if norm <= 1e-12 {
        return Err(ObservationError::DegenerateBar { norm });
    }
    Ok(v / norm)
}

fn project_in(camera: &Camera, index: usize, point: &Point3<f64>) -> Result<Vector2<f64>, ObservationError> {
    camera.project(point).map_err(|depth| depth_error(index, depth))
}

fn measure_in<R: Rng + ?Sized>(
    camera: &Camera,
    index: usize,
    point: &Point3<f64>,
    rng: &mut R,
) -> Result<Vector2<f64>, ObservationError> {
    camera.measure(point, rng).map_err(|depth| depth_error(index, depth))
}

fn depth_error(camera: usize, depth: f64) -> ObservationError {
    if depth.is_nan() {
        ObservationError::NotFinite
    } else {
        ObservationError::BehindCamera { camera, depth }
    }
}
