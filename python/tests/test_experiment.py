"""run_experiment against `cargo xtask run` of the same file and seed."""

import json
import os
import shutil
import subprocess

import numpy as np
import pytest

import visuomotor as vm

# Keys that belong to the process that ran the experiment.
PROCESS_KEYS = {"wall_time_s", "wall_time_earlier_parts_s", "threads"}


def test_run_experiment_equals_the_command_line(root, tmp_path):
    summary, metrics = vm.run_experiment(root / "configs/chapter12.ron", seed=3, steps=500)
    assert summary["seed"] == 3 and summary["steps"] == 500
    assert metrics["step"][-1] == 500 and metrics["position_pct"].dtype == np.float64
    xtask = shutil.which("cargo")
    if xtask is None:
        pytest.skip("no cargo to compare with")
    out = tmp_path / "run"
    subprocess.run(["cargo", "xtask", "run", "configs/chapter12.ron", "--seed", "3", "--steps", "500",
                    "--no-figures", "--out", str(out)], cwd=root, check=True, capture_output=True)
    written = json.loads((out / "summary.json").read_text())
    assert set(written) == set(summary)
    for key in set(written) - PROCESS_KEYS:
        assert written[key] == summary[key], key
    lines = (out / "metrics.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header == list(metrics)
    for j, name in enumerate(header):
        column = [float(r.split(",")[j]) if r.split(",")[j] else np.nan for r in lines[1:]]
        assert np.array_equal(np.array(column), metrics[name].astype(float), equal_nan=True), name


def test_a_bad_experiment_file_names_its_place(tmp_path, root):
    bad = tmp_path / "bad.ron"
    bad.write_text((root / "configs/chapter12.ron").read_text().replace("steps: 10000", "stepz: 10000", 1))
    with pytest.raises(ValueError, match=r"bad.ron:\d+:\d+"):
        vm.run_experiment(bad)
    with pytest.raises(OSError):
        vm.run_experiment(tmp_path / "missing.ron")
    with pytest.raises(ValueError, match="steps"):
        vm.run_experiment(root / "configs/chapter12.ron", steps=0)
