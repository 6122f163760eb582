//! Stopping and resuming through the command line: signals, the stop in a later phase, and
//! checkpoints that refuse any edit.

use std::path::Path;
use std::process::Command;

use crate::{TempDir, stderr, xtask};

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
    // The wall time covers both parts: the one before the stop is carried by the checkpoint.
    let (total, earlier) = (
        summary(&parts)["wall_time_s"].as_f64().unwrap(),
        summary(&parts)["wall_time_earlier_parts_s"].as_f64().unwrap(),
    );
    assert!(earlier > 0.0 && total > earlier, "wall time {total} s, of which earlier {earlier} s");
    assert_eq!(summary(&whole)["wall_time_earlier_parts_s"].as_f64(), Some(0.0));
    // A finished run has nothing to resume: said, exit 0, nothing changed.
    let before = read(&parts);
    let o = xtask(&["resume", &parts]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("the run is finished"));
    assert_eq!(read(&parts), before);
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
    // The first periodic checkpoint (after the start's, at step 0) shows the run (and its
    // Ctrl-C handler) is under way.
    let first = Path::new(&out).join("checkpoint.json");
    let started = std::time::Instant::now();
    let step_of = |path: &Path| -> Option<u64> {
        let cp: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
        cp["learner"]["step"].as_u64()
    };
    while step_of(&first).is_none_or(|step| step == 0) {
        assert!(started.elapsed().as_secs() < 60, "no periodic checkpoint within a minute");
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
    assert_eq!(cp["format_version"], 4);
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
        ("\"step\":20,", "\"step\":19,", "edited or damaged"),
        ("\"seed\":1,", "\"seed\":2,", "edited or damaged"),
        (
            "\"format_version\":4",
            "\"format_version\":7",
            "format_version: 7 is not the supported checkpoint version 4",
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
