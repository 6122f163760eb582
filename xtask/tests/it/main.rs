//! The command line: determinism of the written results, and errors for bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("xtask runs")
}

/// A fresh folder under the system's temporary directory, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("visuomotor-xtask-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    fn path(&self, sub: &str) -> String {
        self.0.join(sub).to_string_lossy().into_owned()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn the_same_seed_gives_byte_identical_metrics() {
    let tmp = TempDir::new("determinism");
    let (a, b) = (tmp.path("a"), tmp.path("b"));
    for out in [&a, &b] {
        let o = xtask(&["run", "configs/chapter12.ron", "--steps", "500", "--seed", "7", "--out", out]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let read = |dir: &str, f: &str| std::fs::read(Path::new(dir).join(f)).unwrap();
    assert_eq!(read(&a, "metrics.csv"), read(&b, "metrics.csv"));
    let csv = String::from_utf8(read(&a, "metrics.csv")).unwrap();
    assert!(csv.starts_with("step,position_m,position_pct,orientation_deg,"));
    assert_eq!(csv.lines().count(), 1 + 6, "header and tests at steps 0, 100, ..., 500");
    let summary: serde_json::Value = serde_json::from_slice(&read(&a, "summary.json")).unwrap();
    assert_eq!(summary["seed"], 7);
    assert!(summary["final"]["position_m"].as_f64().unwrap() > 0.0);
    assert!(summary["wall_time_s"].as_f64().is_some());
    for fig in ["fig12_5", "fig12_6", "fig12_7"] {
        for ext in ["svg", "png"] {
            assert!(Path::new(&a).join(format!("{fig}.{ext}")).is_file(), "{fig}.{ext}");
        }
    }
}

#[test]
fn an_existing_results_folder_is_not_overwritten() {
    let tmp = TempDir::new("exists");
    let out = tmp.path("r");
    std::fs::create_dir_all(&out).unwrap();
    let o = xtask(&["run", "configs/chapter12.ron", "--steps", "10", "--out", &out, "--no-figures"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert!(std::fs::read_dir(&out).unwrap().next().is_none(), "nothing written");
    let o =
        xtask(&["run", "configs/chapter12.ron", "--steps", "10", "--out", &out, "--no-figures", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn config_errors_name_file_line_and_column() {
    let tmp = TempDir::new("bad");
    let good =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/chapter12.ron")).unwrap();
    let cases = [
        (
            "typo.ron",
            good.replace("    steps: 10000,", "    stpes: 10000,"),
            ":8:5: Unexpected field named `stpes`",
        ),
        ("type.ron", good.replace("    steps: 10000,", "    steps: \"many\","), ":8:11: Expected integer"),
        ("zero.ron", good.replace("    steps: 10000,", "    steps: 0,"), ": steps: must be at least 1"),
        (
            "side.ron",
            good.replace("shape: [3, 3]", "shape: [3, 0]"),
            ": network.levels[1].shape[1]: lattice side of 0",
        ),
    ];
    for (name, text, expected) in cases {
        let path = tmp.path(name);
        std::fs::write(&path, text).unwrap();
        let out = tmp.path(&format!("{name}.out"));
        let o = xtask(&["run", &path, "--out", &out]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains(&format!("{path}{expected}")), "{name}: {err}");
        assert!(!Path::new(&out).exists(), "{name}: nothing written");
    }
}

#[test]
fn urdf_is_written() {
    let tmp = TempDir::new("urdf");
    let out = tmp.path("arm.urdf");
    let o = xtask(&["urdf", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains(r#"<joint name="beta2" type="revolute">"#));
}
