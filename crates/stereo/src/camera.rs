//! A pinhole camera: pose, focal length, optional pixel grid and seeded Gaussian pixel noise.

use nalgebra::{Matrix3, Point3, Vector2, Vector3};
use rand::{Rng, RngExt};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::CameraError;

/// Points at or below this depth along a camera's line of sight are behind it.
pub const MIN_DEPTH: f64 = 1e-9;

/// How a camera is turned.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Orientation {
    /// Looking at `target`, with `up` giving the image's `y` direction.
    LookAt {
        /// The point on the line of sight.
        target: Point3<f64>,
        /// World direction that appears upward in the image.
        up: Vector3<f64>,
    },
    /// Explicit camera axes in world coordinates: `z` the line of sight, `x` and `y` the
    /// image's axes; they must be orthonormal. (Look-at gives `x` right and `y` up as seen
    /// looking along `z`, so `x x y = -z`; either handedness is accepted here.)
    Axes {
        /// Image `x` axis.
        x: Vector3<f64>,
        /// Image `y` axis.
        y: Vector3<f64>,
        /// Line of sight.
        z: Vector3<f64>,
    },
}

/// A serialisable camera description; [`Camera::from_spec`] checks it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Centre of projection.
    pub position: Point3<f64>,
    /// How the camera is turned.
    pub orientation: Orientation,
    /// Focal length `f` (image point = `f (Xc/Zc, Yc/Zc)`).
    pub focal: f64,
    /// Optional pixel pitch: measured image coordinates are rounded to multiples of it.
    #[serde(default)]
    pub pixel_pitch: Option<f64>,
    /// Standard deviation of Gaussian noise added to measured image coordinates (0: none).
    #[serde(default)]
    pub noise_sigma: f64,
}

/// A pinhole camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Centre of projection.
    position: Point3<f64>,
    /// World-to-camera matrix; its rows are the camera axes `x`, `y`, `z` in world
    /// coordinates. Orthonormal by construction.
    rotation: Matrix3<f64>,
    /// Focal length, finite and positive.
    focal: f64,
    /// Pixel pitch, finite and positive when present.
    pixel_pitch: Option<f64>,
    /// Noise standard deviation, finite and not negative.
    noise_sigma: f64,
}

impl Camera {
    /// A noise-free camera at `position` looking at `target`, `up` appearing upward.
    ///
    /// # Errors
    /// Non-finite input, `target == position`, `up` parallel to the line of sight, or a focal
    /// length that is not positive.
    pub fn look_at(
        position: Point3<f64>,
        target: Point3<f64>,
        up: Vector3<f64>,
        focal: f64,
    ) -> Result<Self, CameraError> {
        Self::from_spec(&CameraSpec {
            position,
            orientation: Orientation::LookAt { target, up },
            focal,
            pixel_pitch: None,
            noise_sigma: 0.0,
        })
    }

    /// The camera a [`CameraSpec`] describes.
    ///
    /// # Errors
    /// The first value that does not define a camera.
    pub fn from_spec(spec: &CameraSpec) -> Result<Self, CameraError> {
        finite3("position", &spec.position.coords)?;
        if !(spec.focal.is_finite() && spec.focal > 0.0) {
            return Err(CameraError::Focal { value: spec.focal });
        }
        if let Some(p) = spec.pixel_pitch
            && !(p.is_finite() && p > 0.0)
        {
            return Err(CameraError::PixelPitch { value: p });
        }
        if !(spec.noise_sigma.is_finite() && spec.noise_sigma >= 0.0) {
            return Err(CameraError::NoiseSigma { value: spec.noise_sigma });
        }
        let (x, y, z) = match spec.orientation {
            Orientation::LookAt { target, up } => {
                finite3("orientation.target", &target.coords)?;
                finite3("orientation.up", &up)?;
                let sight = target - spec.position;
                let dist = sight.norm();
                if dist < 1e-12 {
                    return Err(CameraError::TargetAtPosition);
                }
                let z = sight / dist;
                let side = z.cross(&up);
                if side.norm() < 1e-9 * up.norm().max(1e-300) || up.norm() == 0.0 {
                    return Err(CameraError::UpParallelToSight);
                }
                let x = side.normalize();
                (x, x.cross(&z), z)
            }
            Orientation::Axes { x, y, z } => {
                finite3("orientation.x", &x)?;
                finite3("orientation.y", &y)?;
                finite3("orientation.z", &z)?;
                let m = Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]);
                let ortho = (m * m.transpose() - Matrix3::identity()).abs().max();
                let deviation = ortho;
                if deviation > 1e-9 {
                    return Err(CameraError::AxesNotOrthonormal { deviation });
                }
                (x, y, z)
            }
        };
        let rotation = Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]);
        Ok(Self {
            position: spec.position,
            rotation,
            focal: spec.focal,
            pixel_pitch: spec.pixel_pitch,
            noise_sigma: spec.noise_sigma,
        })
    }

    /// Centre of projection.
    #[must_use]
    pub const fn position(&self) -> &Point3<f64> {
        &self.position
    }

    /// World-to-camera matrix (rows: camera axes `x`, `y`, `z` in world coordinates).
    #[must_use]
    pub const fn rotation(&self) -> &Matrix3<f64> {
        &self.rotation
    }

    /// Focal length.
    #[must_use]
    pub const fn focal(&self) -> f64 {
        self.focal
    }

    /// Pixel pitch, if measured coordinates are quantised.
    #[must_use]
    pub const fn pixel_pitch(&self) -> Option<f64> {
        self.pixel_pitch
    }

    /// Standard deviation of the Gaussian pixel noise.
    #[must_use]
    pub const fn noise_sigma(&self) -> f64 {
        self.noise_sigma
    }

    /// Whether measurements are exact projections (no pixel grid, no noise).
    #[must_use]
    pub fn is_ideal(&self) -> bool {
        self.pixel_pitch.is_none() && self.noise_sigma == 0.0
    }

    /// The point in camera coordinates.
    #[must_use]
    pub fn to_camera(&self, point: &Point3<f64>) -> Vector3<f64> {
        self.rotation * (point - self.position)
    }

    /// Depth of a point along the line of sight (camera `z`).
    #[must_use]
    pub fn depth(&self, point: &Point3<f64>) -> f64 {
        self.to_camera(point).z
    }

    /// The exact image point `f (Xc/Zc, Yc/Zc)`.
    ///
    /// # Errors
    /// The depth `Zc` if the point is at or below [`MIN_DEPTH`] (behind the camera), or NaN if
    /// the point is not finite.
    pub fn project(&self, point: &Point3<f64>) -> Result<Vector2<f64>, f64> {
        let c = self.to_camera(point);
        if c.z.is_nan() || c.z <= MIN_DEPTH || !c.x.is_finite() || !c.y.is_finite() || !c.z.is_finite() {
            return Err(c.z);
        }
        Ok(self.focal * Vector2::new(c.x / c.z, c.y / c.z))
    }

    /// The measured image point: the exact projection plus Gaussian noise of standard
    /// deviation [`Camera::noise_sigma`] drawn from `rng`, rounded to the pixel grid if there is
    /// one. An ideal camera draws nothing from `rng`.
    ///
    /// # Errors
    /// As [`Camera::project`].
    pub fn measure<R: Rng + ?Sized>(&self, point: &Point3<f64>, rng: &mut R) -> Result<Vector2<f64>, f64> {
        let mut p = self.project(point)?;
        if self.noise_sigma > 0.0 {
            let (x, y): (f64, f64) = (rng.sample(StandardNormal), rng.sample(StandardNormal));
            p += self.noise_sigma * Vector2::new(x, y);
        }
        if let Some(pitch) = self.pixel_pitch {
            p = p.map(|v| (v / pitch).round() * pitch);
        }
        Ok(p)
    }
}

fn finite3(field: &'static str, v: &Vector3<f64>) -> Result<(), CameraError> {
    if v.iter().all(|x| x.is_finite()) { Ok(()) } else { Err(CameraError::NotFinite { field }) }
}
