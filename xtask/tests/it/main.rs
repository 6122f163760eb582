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

/// The corpus of malformed experiment files in `tests/data/invalid-configs/`: each file's first
/// line says what the error must read after the file's path. Every one exits with code 2 and
/// writes nothing.
#[test]
fn every_malformed_config_names_its_place() {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/invalid-configs"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    assert!(files.len() >= 20, "{} files", files.len());
    let tmp = TempDir::new("invalid");
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let expected =
            text.lines().next().and_then(|l| l.strip_prefix("// expect: ")).expect("an expect line");
        let out = tmp.path(file.file_name().unwrap().to_str().unwrap());
        let path = file.to_string_lossy().into_owned();
        let o = xtask(&["run", &path, "--out", &out]);
        assert_eq!(o.status.code(), Some(2), "{path}: {}", stderr(&o));
        let first = stderr(&o).lines().next().unwrap_or_default().to_owned();
        assert_eq!(first, format!("error: {path}{expected}"), "{path}");
        assert!(!Path::new(&out).exists(), "{path}: nothing written");
    }
}

#[test]
fn a_run_stopped_and_resumed_writes_the_same_metrics() {
    let tmp = TempDir::new("resume");
    let (whole, parts) = (tmp.path("whole"), tmp.path("parts"));
    let args = ["run", "configs/chapter12.ron", "--steps", "700", "--no-figures", "--threads", "1"];
    let o = xtask(&[&args[..], &["--out", &whole]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = xtask(
        &[&args[..], &["--out", &parts, "--stop-at-step", "333", "--checkpoint-every", "100"]].concat(),
    );
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("cargo xtask resume"), "{}", stderr(&o));
    let checkpoint = Path::new(&parts).join("checkpoint.json");
    assert!(checkpoint.is_file());
    assert!(!Path::new(&parts).join("summary.json").exists());
    // The partial metrics hold the tests so far, complete lines only.
    let partial = std::fs::read_to_string(Path::new(&parts).join("metrics.csv")).unwrap();
    assert_eq!(partial.lines().count(), 1 + 4, "header and tests at 0, 100, 200, 300");
    let o = xtask(&["resume", &parts, "--no-figures", "--threads", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let read = |dir: &str| std::fs::read(Path::new(dir).join("metrics.csv")).unwrap();
    assert_eq!(read(&whole), read(&parts), "byte-identical metrics");
    assert!(!checkpoint.exists(), "the checkpoint is removed once the run is complete");
    let summary = |dir: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(Path::new(dir).join("summary.json")).unwrap()).unwrap()
    };
    assert_eq!(summary(&whole)["final"], summary(&parts)["final"]);
}

#[test]
fn ctrl_c_saves_a_checkpoint_and_the_run_resumes() {
    interrupted_run_resumes(nix::sys::signal::Signal::SIGINT, 130);
}

#[test]
fn sigterm_saves_a_checkpoint_and_the_run_resumes() {
    interrupted_run_resumes(nix::sys::signal::Signal::SIGTERM, 143);
}

fn interrupted_run_resumes(signal: nix::sys::signal::Signal, code: i32) {
    let tmp = TempDir::new(&format!("signal{code}"));
    let out = tmp.path("long");
    // Long enough (a few seconds) to be interrupted in the middle.
    let child = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args([
            "run",
            "configs/chapter12.ron",
            "--steps",
            "400000",
            "--no-figures",
            "--threads",
            "1",
            "--out",
            &out,
            "--checkpoint-every",
            "20000",
        ])
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The first periodic checkpoint shows the run (and its Ctrl-C handler) is under way.
    let first = Path::new(&out).join("checkpoint.json");
    let started = std::time::Instant::now();
    while !first.exists() {
        assert!(started.elapsed().as_secs() < 60, "no checkpoint within a minute");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let pid = nix::unistd::Pid::from_raw(i32::try_from(child.id()).unwrap());
    nix::sys::signal::kill(pid, signal).unwrap();
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(code), "{}", stderr(&o));
    assert!(!Path::new(&out).join(".lock").exists(), "the lock is released");
    let text = std::fs::read_to_string(Path::new(&out).join("checkpoint.json")).unwrap();
    let cp: serde_json::Value = serde_json::from_str(&text).unwrap();
    let step = cp["learner"]["step"].as_u64().unwrap();
    assert!(step > 20_000 && step < 400_000, "stopped at step {step}");
    assert_eq!(cp["format_version"], 2);
    assert_eq!(cp["options"]["checkpoint_every"], 20000, "the run's options are kept");
    let o = xtask(&["resume", &out, "--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let metrics = std::fs::read_to_string(Path::new(&out).join("metrics.csv")).unwrap();
    assert_eq!(metrics.lines().count(), 1 + 4001, "every test of the whole run");
    assert!(!Path::new(&out).join("checkpoint.json").exists());
}

#[test]
fn a_damaged_checkpoint_is_refused() {
    let tmp = TempDir::new("damaged");
    let dir = tmp.path("r");
    let o = xtask(&[
        "run",
        "configs/chapter12.ron",
        "--steps",
        "50",
        "--no-figures",
        "--out",
        &dir,
        "--stop-at-step",
        "20",
    ]);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let path = Path::new(&dir).join("checkpoint.json");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, &text[..text.len() / 2]).unwrap();
    let o = xtask(&["resume", &dir]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("checkpoint.json:1:"), "{}", stderr(&o));
    // Any edit is refused: the step, a weight, the config, the version.
    let edits = [
        ("\"step\":20}", "\"step\":19}", "edited or damaged"),
        ("\"seed\":1,", "\"seed\":2,", "edited or damaged"),
        (
            "\"format_version\":2",
            "\"format_version\":7",
            "format_version: 7 is not the supported checkpoint version 2",
        ),
        ("\"word_pos\":[", "\"word_pos\":[1", "edited or damaged"),
    ];
    for (from, to, why) in edits {
        assert!(text.contains(from), "{from} in the checkpoint");
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        let o = xtask(&["resume", &dir]);
        assert_eq!(o.status.code(), Some(2), "{from} -> {to}: {}", stderr(&o));
        assert!(stderr(&o).contains(why), "{from} -> {to}: {}", stderr(&o));
    }
    // Intact, it resumes, with the options it was started with (no figures).
    std::fs::write(&path, &text).unwrap();
    let o = xtask(&["resume", &dir]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!Path::new(&dir).join("fig12_7.svg").exists(), "--no-figures was kept");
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

#[test]
fn analyse_reports_every_leaf_of_a_trained_learner() {
    let tmp = TempDir::new("analyse");
    let out = tmp.path("run");
    let o = xtask(&["run", "configs/chapter12.ron", "--steps", "2000", "--no-figures", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(Path::new(&out).join("learner.json").is_file());
    let o = xtask(&["analyse", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("504 leaves analysed"), "{table}");
    for row in ["cond(A)", "cond(A J)", "|A - J+| / |J+|", "rho(I - A J)", "eig(A J): real part"] {
        assert!(table.contains(row), "{row} missing:\n{table}");
    }
    for f in ["analysis.txt", "analysis.csv", "analysis.json", "analysis.svg", "analysis.png"] {
        assert!(Path::new(&out).join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(Path::new(&out).join("analysis.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 504);
    // Trained, most local maps contract: the eigenvalues of A J gather near 1.
    let leaves: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(Path::new(&out).join("analysis.json")).unwrap())
            .unwrap();
    let rho: Vec<f64> =
        leaves.as_array().unwrap().iter().map(|l| l["contraction"].as_f64().unwrap()).collect();
    let contracting = rho.iter().filter(|&&r| r < 1.0).count();
    assert!(contracting > 400, "{contracting} of 504 leaves contract");
    // The wins of the leaves add up to the test set.
    let wins: u64 = leaves.as_array().unwrap().iter().map(|l| l["wins"].as_u64().unwrap()).sum();
    assert_eq!(wins, 1000);
    // A checkpoint serves as well.
    let stopped = tmp.path("stopped");
    let o = xtask(&[
        "run",
        "configs/chapter12.ron",
        "--steps",
        "2000",
        "--stop-at-step",
        "700",
        "--out",
        &stopped,
    ]);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let o = xtask(&["analyse", &stopped]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("504 leaves analysed"));
    // A folder with neither, or no folder, is refused with exit code 2.
    std::fs::create_dir_all(tmp.path("empty")).unwrap();
    let o = xtask(&["analyse", &tmp.path("empty")]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("holds neither learner.json nor checkpoint.json"), "{}", stderr(&o));
    let o = xtask(&["analyse", &tmp.path("nothing-here")]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a results folder"), "{}", stderr(&o));
}

#[test]
fn of_two_runs_into_one_folder_one_wins_and_nothing_mixes() {
    let tmp = TempDir::new("race");
    let spawn = |seed: &str, out: &str, force: bool| {
        let mut args = vec![
            "run",
            "configs/chapter12.ron",
            "--steps",
            "300",
            "--no-figures",
            "--seed",
            seed,
            "--out",
            out,
        ];
        if force {
            args.push("--force");
        }
        Command::new(env!("CARGO_BIN_EXE_xtask"))
            .args(&args)
            .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    // The metrics each seed gives on its own.
    let mut reference = Vec::new();
    for seed in ["1", "2"] {
        let out = tmp.path(&format!("ref{seed}"));
        assert!(spawn(seed, &out, false).wait().unwrap().success());
        reference.push(std::fs::read(Path::new(&out).join("metrics.csv")).unwrap());
    }
    for (round, force) in [false, true].into_iter().cycle().take(10).enumerate() {
        let out = tmp.path(&format!("race{round}"));
        if force {
            std::fs::create_dir_all(&out).unwrap();
        }
        let (a, b) = (spawn("1", &out, force), spawn("2", &out, force));
        let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
        let codes = [a.status.code(), b.status.code()];
        // Both may succeed when one finishes before the other claims the folder with --force.
        let winners: Vec<usize> = (0..2).filter(|&i| codes[i] == Some(0)).collect();
        assert!(!winners.is_empty(), "round {round}: {codes:?}");
        for (i, o) in [&a, &b].iter().enumerate() {
            if codes[i] != Some(0) {
                assert_eq!(codes[i], Some(2), "round {round}: {}", stderr(o));
                let e = stderr(o);
                assert!(
                    e.contains("results folder exists") || e.contains("another run is using this folder"),
                    "{e}"
                );
            }
        }
        let metrics = std::fs::read(Path::new(&out).join("metrics.csv")).unwrap();
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(Path::new(&out).join("summary.json")).unwrap()).unwrap();
        let seed = summary["seed"].as_u64().unwrap() as usize;
        assert_eq!(metrics, reference[seed - 1], "round {round}: summary of seed {seed}, metrics of another");
        assert!(!Path::new(&out).join(".lock").exists());
    }
}

#[test]
fn force_replaces_the_old_run_whole() {
    let tmp = TempDir::new("force");
    let out = tmp.path("r");
    let o = xtask(&["run", "configs/chapter12.ron", "--steps", "200", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(Path::new(&out).join("fig12_7.png").is_file());
    let o =
        xtask(&["run", "configs/chapter12.ron", "--steps", "200", "--no-figures", "--force", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!Path::new(&out).join("fig12_7.png").exists(), "the old run's figures are gone");
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp") && n != ".lock"), "{names:?}");
}

#[test]
fn a_run_stopped_after_training_resumes_to_the_same_grasps() {
    let tmp = TempDir::new("phase");
    let (whole, stopped) = (tmp.path("whole"), tmp.path("stopped"));
    fn args(out: &str) -> Vec<&str> {
        vec!["run", "configs/grasp.ron", "--steps", "400", "--no-figures", "--out", out]
    }
    let o = xtask(&args(&whole));
    assert!(o.status.success(), "{}", stderr(&o));
    let mut a = args(&stopped);
    a.push("--stop-at-phase");
    let o = xtask(&a);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let o = xtask(&["resume", &stopped]);
    assert!(o.status.success(), "{}", stderr(&o));
    let read = |dir: &str, f: &str| std::fs::read_to_string(Path::new(dir).join(f)).unwrap();
    assert_eq!(read(&whole, "metrics.csv"), read(&stopped, "metrics.csv"));
    let grasps = |dir: &str| {
        let v: serde_json::Value = serde_json::from_str(&read(dir, "summary.json")).unwrap();
        v["grasps"].clone()
    };
    assert_eq!(grasps(&whole), grasps(&stopped));
}

#[test]
fn odd_but_valid_configs_run_and_absurd_overrides_are_refused() {
    let tmp = TempDir::new("odd");
    // A byte-order mark before the text, and a top level that sees only camera 1's image.
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/chapter12.ron")).unwrap();
    let odd =
        format!("\u{feff}{}", text.replacen("input: (start: 0, end: 4),", "input: (start: 0, end: 2),", 1));
    let file = tmp.path("odd.ron");
    std::fs::write(&file, odd).unwrap();
    let out = tmp.path("odd");
    let o = xtask(&["run", &file, "--steps", "300", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(Path::new(&out).join("fig12_7.svg").is_file());
    assert!(!Path::new(&out).join("fig12_5.svg").exists(), "no Fig. 12.5 without both image points");
    // --steps u64::MAX: refused with the estimate, nothing written.
    let out = tmp.path("forever");
    let o = xtask(&["run", "configs/chapter12.ron", "--steps", "18446744073709551615", "--out", &out]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("estimated to"), "{}", stderr(&o));
    assert!(!Path::new(&out).exists());
}
