//! SIGKILL at random points of a run (training, a checkpoint being written, the grasp tests,
//! the direct approach's training, the results being written, the first moments before any
//! checkpoint; some resumed runs killed again),
//! then `resume` with no manual step: the same `metrics.csv`, byte for byte, as a run never
//! killed. The lock a killed run held is released by the operating system, so nothing is left
//! for a person to clean up.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::{TempDir, stderr, xtask};

/// The run killed: the grasp strategy with its comparison (training, grasp tests, the direct
/// approach's training, its grasp tests), shortened so that a kill test takes seconds.
const RUN: [&str; 8] =
    ["run", "configs/grasp.ron", "--steps", "400", "--no-figures", "--threads", "1", "--seed"];

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("xtask starts")
}

/// Kills `child` with SIGKILL after `delay`, or as soon as a temporary file of a checkpoint
/// being written appears in `dir` after `delay` (if `mid_write`); whether it was killed
/// (rather than finished first).
fn kill_after(mut child: Child, delay: Duration, dir: &Path, mid_write: bool) -> bool {
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return false;
        }
        let due = start.elapsed() >= delay;
        let writing = || {
            std::fs::read_dir(dir).is_ok_and(|entries| {
                entries.flatten().any(|e| {
                    let n = e.file_name().to_string_lossy().into_owned();
                    n.starts_with(".checkpoint.json.") && n.ends_with(".tmp")
                })
            })
        };
        if due && (!mid_write || writing() || start.elapsed() > delay * 4 + Duration::from_secs(5)) {
            break;
        }
        std::thread::sleep(if mid_write && due {
            Duration::from_micros(50)
        } else {
            Duration::from_millis(1)
        });
    }
    let pid = nix::unistd::Pid::from_raw(i32::try_from(child.id()).unwrap());
    let _ = nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGKILL);
    let status = child.wait().expect("wait");
    use std::os::unix::process::ExitStatusExt as _;
    status.signal() == Some(9)
}

/// A small deterministic generator of the kill times (xorshift), so that a failure can be
/// replayed with the same schedule.
struct Times(u64);

impl Times {
    fn next_unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn runs_killed_at_random_points_resume_to_the_same_metrics() {
    let tmp = TempDir::new("kills");
    let read = |dir: &str| std::fs::read(Path::new(dir).join("metrics.csv")).expect("metrics.csv");
    // The run never killed, and the same with a checkpoint every two steps (timed: the kills
    // are spread over its length).
    let whole = tmp.path("whole");
    let o = xtask(&[&RUN[..], &["1", "--out", &whole]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let timed = tmp.path("timed");
    let start = Instant::now();
    let o = xtask(&[&RUN[..], &["1", "--checkpoint-every", "2", "--out", &timed]].concat());
    let length = start.elapsed();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read(&whole), read(&timed), "checkpoints change nothing");

    // How long training alone takes without periodic checkpoints (the hidden option stops
    // the run as Ctrl-C would once training is done), and the whole run.
    let (trained, plain) = (tmp.path("trained"), tmp.path("plain"));
    let start = Instant::now();
    let o = xtask(&[&RUN[..], &["1", "--stop-at-phase", "--out", &trained]].concat());
    let training = start.elapsed();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let start = Instant::now();
    let o = xtask(&[&RUN[..], &["1", "--out", &plain]].concat());
    let plain_length = start.elapsed();
    assert!(o.status.success(), "{}", stderr(&o));

    let mut times = Times(0x9e37_79b9_7f4a_7c15);
    let (mut killed, mut in_training, mut after_training, mut mid_write, mut twice) = (0, 0, 0, 0, 0);
    let mut unrecorded = 0;
    // Eight kills stratified over a run checkpointing every two steps (mostly training and
    // checkpoints being written; every fifth waits for a checkpoint's temporary file), then six
    // over the later phases of a run with only its start's checkpoint (the grasp tests, the
    // direct approach's training and its grasp tests, the results being written).
    let mut points: Vec<(bool, f64)> = Vec::new();
    for (every, parts) in [(true, 8), (false, 6)] {
        for i in 0..parts {
            points.push((every, (f64::from(i) + times.next_unit()) / f64::from(parts)));
        }
    }
    // And two in the first moments of a run with no periodic checkpoint (before and while it
    // trains: only its start record is on disk).
    points.push((false, -0.1));
    points.push((false, -0.7));
    for (i, &(every, fraction)) in points.iter().enumerate() {
        let out = tmp.path(&format!("k{i}"));
        let options: &[&str] = if every { &["--checkpoint-every", "2"] } else { &[] };
        let writing = every && i % 5 == 1;
        // A run that finishes before its kill is tried again, sooner.
        let mut delay = if every {
            length.mul_f64(0.97 * fraction)
        } else if fraction < 0.0 {
            training.mul_f64(-fraction)
        } else {
            let late = training.mul_f64(1.3);
            late + plain_length.saturating_sub(late).mul_f64(0.95 * fraction)
        };
        let mut was_killed = false;
        for _ in 0..4 {
            let _ = std::fs::remove_dir_all(&out);
            let child = spawn(&[&RUN[..], &["1", "--out", &out], options].concat());
            if kill_after(child, delay, Path::new(&out), writing) {
                was_killed = true;
                break;
            }
            assert_eq!(read(&out), read(&whole), "kill point {i}: finished run");
            delay = delay.mul_f64(0.8);
        }
        if !was_killed {
            continue;
        }
        killed += 1;
        let dir = Path::new(&out);
        let left: Vec<String> = std::fs::read_dir(dir)
            .map(|d| d.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect())
            .unwrap_or_default();
        if left.iter().any(|n| n.starts_with(".checkpoint.json.") && n.ends_with(".tmp")) {
            mid_write += 1;
        }
        // Where the kill fell: the last periodic checkpoint's step, or the time.
        let step = std::fs::read_to_string(dir.join("checkpoint.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|cp| cp["learner"]["step"].as_u64());
        if (every && step == Some(398)) || (!every && fraction > 0.0) {
            after_training += 1;
        } else {
            in_training += 1;
        }
        // Killed in the moment between taking its folder and recording its start, a run leaves
        // nothing to resume: `resume` says so, and the run given again takes the folder.
        if !dir.join("start.json").exists() && !dir.join("checkpoint.json").exists() {
            let o = xtask(&["resume", &out]);
            assert_eq!(o.status.code(), Some(2), "kill point {i}: {}", stderr(&o));
            assert!(stderr(&o).contains("killed before it recorded its start"), "{}", stderr(&o));
            let o = xtask(&[&RUN[..], &["1", "--out", &out], options].concat());
            assert!(o.status.success(), "kill point {i}: run again: {}", stderr(&o));
            assert_eq!(read(&out), read(&whole), "kill point {i}: run again: metrics differ");
            unrecorded += 1;
            continue;
        }
        // Every third killed run is killed again while it resumes.
        if killed % 3 == 0 {
            let child = spawn(&["resume", &out]);
            if kill_after(child, delay.mul_f64(0.5 * times.next_unit()), dir, false) {
                twice += 1;
            }
        }
        let o = xtask(&["resume", &out]);
        assert!(o.status.success(), "kill point {i} ({delay:?} into the run, left {left:?}): {}", stderr(&o));
        assert_eq!(read(&out), read(&whole), "kill point {i} ({delay:?}): metrics differ");
        assert!(dir.join("summary.json").is_file(), "kill point {i}");
        assert!(!dir.join("checkpoint.json").exists(), "kill point {i}: the checkpoint is removed");
        let names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.ends_with(".tmp") && n != ".lock"), "kill point {i}: {names:?}");
    }
    eprintln!(
        "{killed} runs killed ({in_training} in training, {after_training} after it, {mid_write} with a checkpoint half-written, {twice} killed again while resuming, {unrecorded} before recording their start); runs of {length:?} (a checkpoint every two steps) and {plain_length:?} (training {training:?})"
    );
    assert!(
        killed - unrecorded >= 10,
        "only {} of {} runs were killed after recording their start",
        killed - unrecorded,
        points.len()
    );
    assert!(after_training >= 3, "only {after_training} kills fell after training");
}

#[test]
fn a_live_run_still_holds_its_folder_and_a_dead_one_does_not() {
    let tmp = TempDir::new("live");
    let out = tmp.path("r");
    let args = ["run", "configs/chapter12.ron", "--steps", "400000", "--no-figures", "--threads", "1"];
    let mut live = spawn(&[&args[..], &["--out", &out, "--checkpoint-every", "20000"]].concat());
    let checkpoint = Path::new(&out).join("checkpoint.json");
    let started = Instant::now();
    while !checkpoint.exists() {
        assert!(started.elapsed().as_secs() < 60, "no checkpoint within a minute");
        std::thread::sleep(Duration::from_millis(5));
    }
    // While it lives, neither a resume nor a forced new run may take the folder.
    for other in [&["resume", &out][..], &[&args[..], &["--out", &out, "--force"]].concat()] {
        let o = xtask(other);
        assert_eq!(o.status.code(), Some(2), "{other:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("another run is using this folder"), "{}", stderr(&o));
    }
    let pid = nix::unistd::Pid::from_raw(i32::try_from(live.id()).unwrap());
    nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGKILL).unwrap();
    live.wait().unwrap();
    // Dead, it holds nothing: the lock file may remain, but a resume takes the folder at once
    // (it is still running, not refused, half a second later).
    let child = spawn(&["resume", &out]);
    assert!(kill_after(child, Duration::from_millis(500), Path::new(&out), false), "the resume ran");
}

#[test]
fn a_folder_a_run_died_in_before_recording_its_start_is_said_so_and_taken_again() {
    let tmp = TempDir::new("unrecorded");
    let out = tmp.path("r");
    // What a run killed between taking its folder and recording its start leaves.
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(Path::new(&out).join(".lock"), "12345\n").unwrap();
    std::fs::write(Path::new(&out).join(".start.json.12345.0.tmp"), "{\"format_vers").unwrap();
    let o = xtask(&["resume", &out]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("killed before it recorded its start"), "{}", stderr(&o));
    let o = xtask(&["run", "configs/chapter12.ron", "--steps", "100", "--no-figures", "--out", &out]);
    assert!(o.status.success(), "taken again without --force: {}", stderr(&o));
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp") && n != ".lock" && n != "start.json"), "{names:?}");
}
