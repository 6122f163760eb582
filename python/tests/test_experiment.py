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


def shortened(root, tmp_path, name, cylinders, every):
    """A copy of `configs/NAME.ron` testing `cylinders` targets every `every` steps, its URDF
    (named relative to the experiment file's folder) given by an absolute path."""
    text = (root / "configs" / f"{name}.ron").read_text()
    for old, new in [("cylinders: ", f"cylinders: {cylinders}, // "), ("every: ", f"every: {every}, // "),
                     ('file: "robots/', f'file: "{root}/configs/robots/')]:
        text = text.replace(old, new, 1)
    path = tmp_path / f"{name}.ron"
    path.write_text(text)
    return path


@pytest.mark.parametrize("name, kind, signal_dim, joints, steps", [
    ("planar20", "planar", 2, 20, 1000),
    ("panda", "urdf", 8, 7, 2000),
])
def test_the_new_tasks_run_from_python_and_learn(root, tmp_path, name, kind, signal_dim, joints, steps):
    # A tenth to a fifth of the files' 10000 steps, 100 test targets every 250 steps: well under
    # a second each.
    path = shortened(root, tmp_path, name, cylinders=100, every=250)
    summary, metrics = vm.run_experiment(path, seed=2, steps=steps)
    task = summary["task"]
    assert (task["kind"].lower(), task["signal_dim"], task["joints"]) == (kind, signal_dim, joints), task
    assert task["has_orientation"] == (kind == "urdf")
    assert summary["steps"] == steps and summary["final"]["step"] == steps
    assert summary["config"]["evaluation"]["cylinders"] == 100
    assert list(metrics["step"]) == list(range(0, steps + 1, 250))
    assert (metrics["failed"] == 0).all()
    for column in ("position_m", "position_pct", "gross_position_m", "position_pct_k1", "position_pct_k10"):
        assert np.isfinite(metrics[column]).all(), (column, metrics[column])
    # Training helps. Measured over seeds 1 to 5: planar20 from about 23 % of the reach to under
    # 0.1 %; panda from about 79 % of the workspace's length and 54 deg to 2 to 17 % and 2 to
    # 12 deg (seed 2 the worst, 17 % and 12 deg).
    pct = metrics["position_pct"]
    assert pct[-1] < 0.3 * pct[0], pct
    assert summary["final"]["position_pct_of_workspace"] == pct[-1]
    # Backtracked corrections never end farther than one correction.
    assert metrics["position_pct_k10"][-1] <= metrics["position_pct_k1"][-1] + 1e-9
    if kind == "urdf":
        deg = metrics["orientation_deg"]
        assert np.isfinite(deg).all() and deg[-1] < 0.5 * deg[0], deg
    else:
        assert pct[-1] < 1.0 and np.isnan(metrics["orientation_deg"]).all(), pct
