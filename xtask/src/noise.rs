//! `cargo xtask noise [CONFIG]`: camera noise and pixel pitch against the floor. For each noise
//! level (both cameras) and each pixel pitch, the experiment is trained and tested, and the
//! floor measured beside it: what exact inverse kinematics reaches from the same noisy
//! measurements with as many corrections (`experiment::floor`). Writes `noise.csv`,
//! `noise.json` and a figure.

use std::fmt::Write as _;
use std::path::PathBuf;

use experiment::LoadError;

use crate::Failure;
use crate::files::write_atomic;
use crate::svg::{Panel, Svg, to_png};

/// `cargo xtask noise [CONFIG] [--sigmas ...] [--pitches ...] [--seeds ...] [--out DIR]`.
#[derive(Debug, clap::Args)]
pub struct Noise {
    /// The experiment file (gripper task).
    #[arg(default_value = "configs/chapter12.ron")]
    config: PathBuf,
    /// Noise levels (standard deviation of each image coordinate, image units), both cameras.
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, 0.001, 0.003, 0.0075, 0.015])]
    sigmas: Vec<f64>,
    /// Pixel pitches (image units), both cameras, without noise.
    #[arg(long, value_delimiter = ',', default_values_t = [0.001, 0.003, 0.01])]
    pitches: Vec<f64>,
    /// Seeds of the runs.
    #[arg(long, value_delimiter = ',', default_values_t = [1])]
    seeds: Vec<u64>,
    /// Results folder.
    #[arg(long, default_value = "results/noise")]
    out: PathBuf,
}

/// One point of the sweep.
#[derive(serde::Serialize)]
struct Point {
    /// "sigma" or "pitch".
    kind: &'static str,
    value: f64,
    seed: u64,
    corrections: usize,
    learner_position_pct: f64,
    learner_orientation_deg: f64,
    floor_position_pct: f64,
    floor_orientation_deg: f64,
    /// The floor's gross move alone (no correction).
    floor_gross_position_pct: f64,
    ratio_position: f64,
    ratio_orientation: f64,
}

impl Noise {
    pub fn run(&self) -> Result<(), Failure> {
        let base = crate::report::read::read_config(&self.config)?;
        if !base.task.has_orientation() {
            return Err(Failure::Input(format!(
                "{}: the noise sweep needs the gripper task",
                self.config.display()
            )));
        }
        for (name, values) in [("--sigmas", &self.sigmas), ("--pitches", &self.pitches)] {
            if let Some(v) = values.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(Failure::Input(format!("{name}: {v} must be finite and not negative")));
            }
        }
        if let Some(p) = self.pitches.iter().find(|p| **p == 0.0) {
            return Err(Failure::Input(format!("--pitches: {p} must be above 0")));
        }
        let mut settings: Vec<(&'static str, f64)> = self.sigmas.iter().map(|&s| ("sigma", s)).collect();
        settings.extend(self.pitches.iter().map(|&p| ("pitch", p)));
        if self.seeds.is_empty() {
            return Err(Failure::Input("--seeds: needs at least one seed".into()));
        }
        let setting = |kind: &str, value: f64, seed: u64| {
            let mut config = base.clone();
            config.seed = seed;
            for c in &mut config.world.cameras {
                match kind {
                    "sigma" => c.noise_sigma = value,
                    _ => {
                        c.noise_sigma = 0.0;
                        c.pixel_pitch = Some(value);
                    }
                }
            }
            let argument = if kind == "sigma" { "--sigmas" } else { "--pitches" };
            config.check().map_err(|e| {
                Failure::Input(format!("{argument}: {value}: {}", LoadError::checked(&self.config, e)))
            })
        };
        let Some(&(kind, value)) = settings.first() else {
            return Err(Failure::Input("--sigmas and --pitches: needs at least one setting".into()));
        };
        // The whole sweep is estimated before anything runs: a run of the checked config (noise
        // changes no cost) and its floor, times the settings and the seeds.
        let first = setting(kind, value, self.seeds[0])?;
        let config = first.config();
        let (dim, joints) = (config.task.input_dim(), config.joints());
        let one = experiment::limits::estimate(config, dim, joints).seconds
            + experiment::limits::floor_seconds(config, config.evaluation.corrections);
        let runs = settings.len() as f64 * self.seeds.len() as f64;
        let field = if self.seeds.len() > settings.len() { "--seeds" } else { "--sigmas and --pitches" };
        experiment::limits::check_seconds(
            field,
            &format!(
                "the sweep of {} settings x {} seeds (a run of {} and its floor each)",
                settings.len(),
                self.seeds.len(),
                self.config.display()
            ),
            one * runs,
            experiment::limits::Budget::default(),
        )
        .map_err(|e| Failure::Input(e.to_string()))?;
        // Every setting checked before anything runs.
        for &(kind, value) in &settings {
            setting(kind, value, self.seeds[0])?;
        }
        let mut points = Vec::new();
        for &(kind, value) in &settings {
            for &seed in &self.seeds {
                let experiment = setting(kind, value, seed)?;
                let report =
                    experiment::run(&experiment, &mut |_| {}).map_err(|e| Failure::Other(e.to_string()))?;
                let last = report.last();
                let k = experiment.config().evaluation.corrections;
                let floor = experiment::floor(&experiment, k).expect("the gripper task has a floor");
                let (f, gross) = (&floor[k], &floor[0]);
                let orientation = last.orientation_deg.unwrap_or(f64::NAN);
                let floor_orientation = f.orientation_deg.unwrap_or(f64::NAN);
                eprintln!(
                    "{kind} {value} seed {seed}: learner {:.3} % / {:.2} deg, floor {:.3} % / {:.2} deg",
                    last.position_pct, orientation, f.position_pct_of_workspace, floor_orientation
                );
                points.push(Point {
                    kind,
                    value,
                    seed,
                    corrections: k,
                    learner_position_pct: last.position_pct,
                    learner_orientation_deg: orientation,
                    floor_position_pct: f.position_pct_of_workspace,
                    floor_orientation_deg: floor_orientation,
                    floor_gross_position_pct: gross.position_pct_of_workspace,
                    ratio_position: last.position_pct / f.position_pct_of_workspace,
                    ratio_orientation: orientation / floor_orientation,
                });
            }
        }
        std::fs::create_dir_all(&self.out)
            .map_err(|e| Failure::Other(format!("{}: {e}", self.out.display())))?;
        let mut csv = String::from(
            "kind,value,seed,corrections,learner_position_pct,learner_orientation_deg,floor_position_pct,floor_orientation_deg,floor_gross_position_pct,ratio_position,ratio_orientation\n",
        );
        for p in &points {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{},{},{},{}",
                p.kind,
                p.value,
                p.seed,
                p.corrections,
                p.learner_position_pct,
                p.learner_orientation_deg,
                p.floor_position_pct,
                p.floor_orientation_deg,
                p.floor_gross_position_pct,
                p.ratio_position,
                p.ratio_orientation
            );
        }
        write_atomic(&self.out.join("noise.csv"), csv.as_bytes())?;
        let json = serde_json::json!({ "config": base, "points": points });
        let text = serde_json::to_string_pretty(&json).map_err(|e| Failure::Other(e.to_string()))?;
        write_atomic(&self.out.join("noise.json"), text.as_bytes())?;
        let svg = figure(&base.name, &points);
        write_atomic(&self.out.join("noise.svg"), svg.as_bytes())?;
        let png = to_png(&svg, 2.0).map_err(|e| Failure::Other(format!("noise.png: {e}")))?;
        write_atomic(&self.out.join("noise.png"), &png)
    }
}

/// Which number of a [`Point`] a line shows.
type Measure<'a> = &'a dyn Fn(&Point) -> f64;

/// Both errors against the noise level, the learner's and the floor's (means over the seeds).
fn figure(name: &str, points: &[Point]) -> String {
    let (w, h, left, top, gap) = (420.0, 300.0, 80.0, 50.0, 90.0);
    let mut svg = Svg::new(left + 2.0 * (w + gap), top + h + 90.0);
    let mut sigmas: Vec<f64> = points.iter().filter(|p| p.kind == "sigma").map(|p| p.value).collect();
    sigmas.dedup();
    let mean = |s: f64, get: &dyn Fn(&Point) -> f64| {
        let v: Vec<f64> = points.iter().filter(|p| p.kind == "sigma" && p.value == s).map(get).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let x_max = sigmas.iter().copied().fold(0.0, f64::max).max(1e-6);
    let parts: [(&str, &str, Measure, Measure); 2] = [
        (
            "positioning error (% of workspace length)",
            "positioning error",
            &|p| p.learner_position_pct,
            &|p| p.floor_position_pct,
        ),
        ("orientation error (degrees)", "orientation error", &|p| p.learner_orientation_deg, &|p| {
            p.floor_orientation_deg
        }),
    ];
    for (index, (label, title, learner, floor)) in parts.iter().enumerate() {
        let l: Vec<(f64, f64)> = sigmas.iter().map(|&s| (s, mean(s, learner))).collect();
        let f: Vec<(f64, f64)> = sigmas.iter().map(|&s| (s, mean(s, floor))).collect();
        let y_max = l.iter().chain(&f).map(|p| p.1).filter(|v| v.is_finite()).fold(0.0, f64::max) * 1.08;
        let panel = Panel {
            left: left + index as f64 * (w + gap),
            top,
            width: w,
            height: h,
            x: (0.0, x_max * 1.05),
            y: (0.0, y_max.max(1e-9)),
        };
        for (series, colour) in [(&l, "#1f4e9c"), (&f, "#888888")] {
            let pts: Vec<_> = series.iter().map(|&(x, y)| panel.map(x, y)).collect();
            svg.polyline(&pts, colour, 1.8);
            for p in &pts {
                svg.circle(*p, 3.0, colour);
            }
        }
        panel.axes(&mut svg, "camera noise sigma (image units)", label, title);
    }
    let y = top + h + 60.0;
    svg.line((left, y - 4.0), (left + 24.0, y - 4.0), "#1f4e9c", 2.0);
    svg.text((left + 30.0, y), "the learner", 11.0, "start", 0.0);
    svg.line((left + 150.0, y - 4.0), (left + 174.0, y - 4.0), "#888888", 2.0);
    svg.text(
        (left + 180.0, y),
        "the floor: exact inverse kinematics from the same noisy measurements, as many corrections",
        11.0,
        "start",
        0.0,
    );
    svg.text(
        (left + w + gap / 2.0, 20.0),
        &format!("Camera noise ({name}): mean test errors against the noise level"),
        14.0,
        "middle",
        0.0,
    );
    svg.finish()
}
