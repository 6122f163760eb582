//! Hostile input through the command line: malformed and absurd configs refused with their
//! place, two runs into one folder, `--force`, odd but valid configs.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{TempDir, stderr, xtask};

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

#[test]
fn the_time_budget_can_be_raised_for_long_runs_and_is_kept_by_the_checkpoint() {
    let tmp = TempDir::new("budget");
    // Chapter 12 is estimated at about 0.6 s: a budget of 0.05 s refuses it, naming the option.
    let out = tmp.path("tight");
    let o = xtask(&["run", "configs/chapter12.ron", "--time-budget", "0.05", "--out", &out]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--time-budget"), "{}", stderr(&o));
    assert!(!Path::new(&out).exists());
    let o = xtask(&["run", "configs/chapter12.ron", "--time-budget", "nan", "--out", &out]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // A budget that fits: the run starts, and its checkpoint keeps the budget.
    let out = tmp.path("fits");
    let o =
        xtask(&["run", "configs/chapter12.ron", "--time-budget", "5", "--stop-at-step", "50", "--out", &out]);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let cp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(Path::new(&out).join("checkpoint.json")).unwrap())
            .unwrap();
    assert_eq!(cp["options"]["time_budget"], 5.0);
    let o = xtask(&["resume", &out, "--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));
}
