//! Properties of the stereo crate: projection, the special-end rule, noise and error paths.

use approx::assert_relative_eq;
use nalgebra::{Point3, Vector2, Vector3};
use proptest::prelude::*;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use stereo::{Camera, CameraError, CameraSpec, ObservationError, Orientation, StereoRig};

fn workspace_point() -> impl Strategy<Value = Point3<f64>> {
    (0.3..=0.7f64, -0.35..=0.35f64, 0.0..=0.2f64).prop_map(|(x, y, z)| Point3::new(x, y, z))
}

fn unit_vector() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..=1.0f64, 0.0..std::f64::consts::TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).sqrt();
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

fn rng() -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(42)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn cylinder_orientation_is_unit_with_non_negative_camera2_y(c in workspace_point(), axis in unit_vector()) {
        let obs = StereoRig::default().observe_cylinder(&c, &axis, 0.1, &mut rng()).expect("visible");
        prop_assert!((obs.orientation.norm() - 1.0).abs() < 1e-12);
        prop_assert!(obs.orientation[3] >= 0.0);
    }

    #[test]
    fn the_special_end_does_not_depend_on_the_axis_sign(c in workspace_point(), axis in unit_vector()) {
        let rig = StereoRig::default();
        let a = rig.observe_cylinder(&c, &axis, 0.1, &mut rng()).expect("visible");
        let b = rig.observe_cylinder(&c, &(-axis), 0.1, &mut rng()).expect("visible");
        prop_assert!((a.orientation - b.orientation).norm() < 1e-12);
    }

    #[test]
    fn the_workspace_is_in_front_of_both_cameras_and_projects_by_the_formula(p in workspace_point()) {
        let rig = StereoRig::default();
        for cam in rig.cameras() {
            let c = cam.to_camera(&p);
            prop_assert!(c.z > 0.5);
            let img = cam.project(&p).expect("in front");
            prop_assert!((img - 4.0 * Vector2::new(c.x / c.z, c.y / c.z)).norm() < 1e-12);
            // The camera frame is a rotation: distances are kept.
            prop_assert!((c.norm() - (p - cam.position()).norm()).abs() < 1e-12);
        }
    }

    #[test]
    fn higher_in_camera2_means_farther_or_higher(p in workspace_point(), step in 0.01..0.05f64) {
        let cam2 = StereoRig::default().cameras()[1];
        let y = |q: Point3<f64>| cam2.project(&q).expect("visible").y;
        prop_assert!(y(p + Vector3::new(step, 0.0, 0.0)) > y(p));
        prop_assert!(y(p + Vector3::new(0.0, 0.0, step)) > y(p));
    }
}

#[test]
fn look_at_target_projects_to_the_image_centre() {
    let rig = StereoRig::default();
    for cam in rig.cameras() {
        assert_relative_eq!(
            cam.project(&Point3::new(0.5, 0.0, 0.1)).unwrap(),
            Vector2::zeros(),
            epsilon = 1e-12
        );
    }
    // Camera 1 looks along +y (roughly): image x is world +x, image y is up.
    let cam1 = rig.cameras()[0];
    let centre = Point3::new(0.5, 0.0, 0.1);
    assert!(cam1.project(&(centre + Vector3::x() * 0.1)).unwrap().x > 0.0);
    assert!(cam1.project(&(centre + Vector3::z() * 0.1)).unwrap().y > 0.0);
}

#[test]
fn a_point_behind_a_camera_is_an_error() {
    let rig = StereoRig::default();
    let behind1 = Point3::new(0.5, -3.0, 1.5);
    match rig.project(&behind1) {
        Err(ObservationError::BehindCamera { camera: 0, depth }) => assert!(depth < 0.0),
        other => panic!("expected camera 1 error, got {other:?}"),
    }
    let at_camera2 = Point3::new(-0.5, 0.3, 1.0);
    assert!(matches!(rig.project(&at_camera2), Err(ObservationError::BehindCamera { camera: 1, .. })));
    let err = rig.observe_cylinder(&Point3::new(0.5, -1.4, 0.7), &Vector3::z(), 0.1, &mut rng()).unwrap_err();
    assert!(err.to_string().contains("behind camera 1"), "{err}");
    assert_eq!(rig.project(&Point3::new(f64::NAN, 0.0, 0.0)), Err(ObservationError::NotFinite));
}

#[test]
fn a_bar_on_the_line_through_both_cameras_vanishes() {
    let rig = StereoRig::default();
    let c1 = *rig.cameras()[0].position();
    let c2 = *rig.cameras()[1].position();
    let centre = nalgebra::center(&c1, &c2);
    let err = rig.observe_cylinder(&centre, &(c2 - c1), 0.1, &mut rng()).unwrap_err();
    assert!(matches!(err, ObservationError::DegenerateBar { .. }), "{err:?}");
    // The same bar seen by the gripper's lights.
    let lights = [centre + 0.05 * (c2 - c1).normalize(), centre - 0.05 * (c2 - c1).normalize()];
    assert!(matches!(
        rig.observe_gripper(&centre, &lights, &mut rng()),
        Err(ObservationError::DegenerateBar { .. })
    ));
}

#[test]
fn bad_cameras_are_rejected() {
    let p = Point3::new(0.0, 0.0, 1.0);
    assert_eq!(Camera::look_at(p, p, Vector3::z(), 4.0), Err(CameraError::TargetAtPosition));
    assert_eq!(Camera::look_at(p, Point3::origin(), Vector3::z(), 4.0), Err(CameraError::UpParallelToSight));
    assert_eq!(
        Camera::look_at(p, Point3::origin(), Vector3::x(), 0.0),
        Err(CameraError::Focal { value: 0.0 })
    );
    assert_eq!(
        Camera::look_at(p, Point3::new(f64::NAN, 0.0, 0.0), Vector3::x(), 1.0),
        Err(CameraError::NotFinite { field: "orientation.target" })
    );
    let spec = CameraSpec {
        position: p,
        orientation: Orientation::Axes { x: Vector3::x(), y: Vector3::y(), z: Vector3::y() },
        focal: 1.0,
        pixel_pitch: None,
        noise_sigma: 0.0,
    };
    assert!(matches!(Camera::from_spec(&spec), Err(CameraError::AxesNotOrthonormal { .. })));
    let bad_pitch = CameraSpec { pixel_pitch: Some(-1.0), ..spec };
    assert_eq!(Camera::from_spec(&bad_pitch), Err(CameraError::PixelPitch { value: -1.0 }));
    let bad_noise = CameraSpec { noise_sigma: -0.1, ..spec };
    assert_eq!(Camera::from_spec(&bad_noise), Err(CameraError::NoiseSigma { value: -0.1 }));
}

#[test]
fn explicit_axes_equal_look_at() {
    let cam = StereoRig::default().cameras()[1];
    let r = cam.rotation();
    let spec = CameraSpec {
        position: *cam.position(),
        orientation: Orientation::Axes {
            x: r.row(0).transpose(),
            y: r.row(1).transpose(),
            z: r.row(2).transpose(),
        },
        focal: 4.0,
        pixel_pitch: None,
        noise_sigma: 0.0,
    };
    let explicit = Camera::from_spec(&spec).unwrap();
    let p = Point3::new(0.4, 0.2, 0.05);
    assert_relative_eq!(explicit.project(&p).unwrap(), cam.project(&p).unwrap(), epsilon = 1e-12);
}

fn noisy_camera(sigma: f64, pitch: Option<f64>) -> Camera {
    Camera::from_spec(&CameraSpec {
        position: Point3::new(0.5, -1.4, 0.7),
        orientation: Orientation::LookAt { target: Point3::new(0.5, 0.0, 0.1), up: Vector3::z() },
        focal: 4.0,
        pixel_pitch: pitch,
        noise_sigma: sigma,
    })
    .unwrap()
}

#[test]
fn pixel_noise_is_seeded_gaussian() {
    let cam = noisy_camera(0.01, None);
    let p = Point3::new(0.5, 0.1, 0.1);
    let exact = cam.project(&p).unwrap();
    let draw = |seed| {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        (0..20_000).map(|_| cam.measure(&p, &mut r).unwrap() - exact).collect::<Vec<_>>()
    };
    let a = draw(1);
    assert_eq!(a, draw(1), "same seed, same noise");
    assert_ne!(a, draw(2));
    let n = a.len() as f64;
    let mean = a.iter().sum::<Vector2<f64>>() / n;
    let var = a.iter().map(|e| e.component_mul(e)).sum::<Vector2<f64>>() / n;
    assert!(mean.norm() < 3e-4, "mean {mean}");
    for v in var.iter() {
        assert!((v.sqrt() - 0.01).abs() < 3e-4, "std {}", v.sqrt());
    }
}

#[test]
fn pixel_grid_rounds_measurements() {
    let cam = noisy_camera(0.0, Some(0.01));
    let p = Point3::new(0.512, 0.13, 0.07);
    let m = cam.measure(&p, &mut rng()).unwrap();
    for (v, e) in m.iter().zip(cam.project(&p).unwrap().iter()) {
        assert!(((v / 0.01) - (v / 0.01).round()).abs() < 1e-9);
        assert!((v - e).abs() <= 0.005 + 1e-12);
    }
    assert!(!cam.is_ideal());
    assert!(StereoRig::default().is_ideal());
}
