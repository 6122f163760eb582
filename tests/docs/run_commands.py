#!/usr/bin/env python3
"""The README and docs as a new user meets them.

1. Every relative link and every file named in backticks of every Markdown page of the
   repository exists (paths under results/ are made by the commands, and are left out).
2. Every command of the README's and docs/*.md's `sh` blocks runs, in the order given (README
   first, then the docs in alphabetical order), in a fresh clone of the repository, and exits
   with 0. The README's test command is left to CI itself (it runs it). A command whose
   comment says "Ctrl-C" is stopped by SIGINT after a few seconds and must exit 130. A command
   given again, word for word, on a later page ran already (results are deterministic, and
   running a finished experiment again only replaces its results): it is named, not run twice.
   A long command may give its short form in its comment, "(shorter: ARGS)": the docs test
   runs it with ARGS in place of the options of the same names (or, for cargo's own
   subcommands, added after the subcommand: `--profile test` builds a benchmark with what the
   tests built), and says so.

    python3 tests/docs/run_commands.py [--links-only] [--keep DIR | --in-place]

3. The numbers a `cargo xtask run` command's comment gives are that run's own, checked against
   the `summary.json` it wrote (results/NAME-seedS, or its --out) when the command ran:
   "X % / Y deg after one correction", "X % / Y deg after ten", "X % after one correction",
   "N moves" (every arm move, `budget.total_moves`), "X % of cylinders grasped end to end"
   and "transit hits X %", each to the digits it is written with. A comment on such a command
   that gives degrees, moves or a result in per cent ("X % /", "X % after", "X % of
   cylinders") in another form fails the check, so a result cannot go unchecked.

With --in-place the commands run in the repository itself, which must then be as a fresh clone
leaves it: no tracked file changed, no untracked file (ignored build and results folders
aside; CI's checkout is a fresh clone). Cargo then reuses what CI has built there: a clone at
another path builds the workspace's own crates again (its packages are named by their path).

Run from the repository's root; the clone shares its target folders (`pip install ./python`
the one CI's Python stage builds in, `target/python`), so nothing is built twice. Every
command's time is printed, and the longest at the end.
"""

import argparse
import json
import os
import pathlib
import re
import shlex
import signal
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
SKIPPED = {"cargo test --workspace"}
MADE_BY_COMMANDS = ("results/", "runs/", "arm.urdf", "report.html", "target/")


def pages():
    found = [ROOT / "README.md"]
    for p in sorted(ROOT.rglob("*.md")):
        parts = p.relative_to(ROOT).parts
        if p != ROOT / "README.md" and not {"target", "fuzz", ".git"} & set(parts) and "node_modules" not in parts:
            found.append(p)
    return found


def check_links():
    problems = []
    for page in pages():
        text = page.read_text()
        for m in re.finditer(r"\]\(([^)#\s]+)(#[^)]*)?\)", text):
            target = m.group(1)
            if re.match(r"[a-z]+:", target):
                continue
            if not (page.parent / target).exists():
                problems.append(f"{page.relative_to(ROOT)}: link to {target}: no such file")
        for m in re.finditer(r"`([A-Za-z0-9_./-]+\.(?:rs|ron|md|toml|py|sh|sbatch|html|csv|json|txt))`", text):
            name = m.group(1)
            if name.startswith(MADE_BY_COMMANDS) or "/" not in name:
                continue
            # docs/ARCHITECTURE.md names a crate's files from the crate's folder (`src/run.rs`).
            crates = [ROOT / "xtask", ROOT / "python", ROOT / "standalone" / "reacher", *(ROOT / "crates").iterdir()]
            in_a_crate = any((c / name).exists() for c in crates)
            if not ((ROOT / name).exists() or (page.parent / name).exists() or in_a_crate):
                problems.append(f"{page.relative_to(ROOT)}: names {name}: no such file")
    return problems


def commands():
    """(page, command, comment) of every sh block, README first."""
    order = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
    out = []
    for page in order:
        for block in re.findall(r"```sh\n(.*?)```", page.read_text(), re.S):
            for line in block.splitlines():
                command, _, comment = line.partition("#")
                command = command.strip()
                if command:
                    out.append((page.relative_to(ROOT), command, comment.strip()))
    return out


def shortened(command, comment):
    """`command` with the options of its comment's "(shorter: ARGS)" put in place."""
    m = re.search(r"\(shorter: ([^)]*)\)", comment)
    if not m:
        return command
    words, short = shlex.split(command), shlex.split(m.group(1))
    if len(short) % 2:
        raise SystemExit(f"shorter form of {command!r}: options and values come in pairs")
    for i in range(0, len(short), 2):
        option, value = short[i], short[i + 1]
        if option in words:
            words[words.index(option) + 1] = value
        elif words[0] == "cargo" and words[1] != "xtask":
            # An option of cargo's own subcommand (`cargo bench --profile test`).
            words[2:2] = [option, value]
        else:
            raise SystemExit(f"shorter form of {command!r}: {option} is not one of its options")
    return shlex.join(words)


NUMBER = r"(\d[\d,]*(?:\.\d+)?)"
# (phrase in a run command's comment, the summary.json values its numbers are), each value a
# function of the summary; percentages of shares are given in per cent.
CLAIMS = [
    (rf"{NUMBER} % / {NUMBER} deg after one correction",
     [lambda s: s["final"]["position_pct_of_workspace"], lambda s: s["final"]["orientation_deg"]]),
    (rf"{NUMBER} % / {NUMBER} deg after ten",
     [lambda s: by_k(s, 10)["position_pct_of_workspace"], lambda s: by_k(s, 10)["orientation_deg"]]),
    (rf"{NUMBER} % after one correction", [lambda s: s["final"]["position_pct_of_workspace"]]),
    (rf"{NUMBER} moves", [lambda s: s["budget"]["total_moves"]]),
    (rf"{NUMBER} % of cylinders grasped end to end",
     [lambda s: 100 * s["grasps"][0]["stats"]["end_to_end_success_rate"]]),
    (rf"transit hits {NUMBER} %", [lambda s: 100 * s["grasps"][0]["stats"]["transit_collision_rate"]]),
]


def by_k(summary, k):
    return next(c for c in summary["final"]["by_corrections"] if c["corrections"] == k)


def results_dir(clone, words):
    """The folder a `cargo xtask run CONFIG [options]` command writes its results to."""
    if "--out" in words:
        return clone / words[words.index("--out") + 1]
    config = words[3] if len(words) > 3 and not words[3].startswith("-") else "configs/chapter12.ron"
    name = re.search(r'\bname:\s*"([^"]*)"', (clone / config).read_text()).group(1)
    seed = words[words.index("--seed") + 1] if "--seed" in words else "1"
    return clone / "results" / f"{name}-seed{seed}"


def check_claims(clone, words, comment):
    """The problems of the numbers in a run command's comment against the run's summary.json;
    the claims checked."""
    if words[:3] != ["cargo", "xtask", "run"] or not re.search(r"\d", comment):
        return [], []
    summary = json.loads((results_dir(clone, words) / "summary.json").read_text())
    problems, checked, rest = [], [], comment
    for pattern, values in CLAIMS:
        for m in re.finditer(pattern, rest):
            for written, value in zip(m.groups(), values):
                digits = len(written.partition(".")[2])
                actual = value(summary)
                if f"{actual:,.{digits}f}".replace(",", "") != written.replace(",", ""):
                    problems.append(f"{written!r} in {m.group(0)!r}: the run gives {actual}")
            checked.append(m.group(0))
        rest = re.sub(pattern, "", rest)
    left = re.findall(rf"{NUMBER} (?:deg|moves)\b|{NUMBER} % (?:/|after|of cylinders)", rest)
    if left:
        problems.append(f"numbers not in a checked form: {left} in {comment!r}")
    return problems, checked


def run_all(clone):
    env = dict(os.environ, CARGO_TARGET_DIR=str(ROOT / "target"))
    failures, ran, times = [], set(), []
    for page, command, comment in commands():
        if command in SKIPPED:
            print(f"[{page}] skipped (CI runs it): {command}", flush=True)
            continue
        if command in ran:
            print(f"[{page}] ran above: {command}", flush=True)
            continue
        ran.add(command)
        run = shortened(command, comment)
        if run != command:
            print(f"[{page}] in its shorter form: {run}", flush=True)
        words = shlex.split(run)
        this_env = env
        if words[:2] == ["pip", "install"]:
            this_env = dict(env, CARGO_TARGET_DIR=str(ROOT / "target" / "python"))
        start = time.monotonic()
        interrupt = "ctrl-c" in comment.lower()
        proc = subprocess.Popen(words, cwd=clone, env=this_env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                start_new_session=True)
        if interrupt:
            time.sleep(8)
            os.killpg(proc.pid, signal.SIGINT)
        output, _ = proc.communicate()
        took = time.monotonic() - start
        # cargo passes the xtask's exit code on; an interrupted run must say 130.
        expected = 130 if interrupt else 0
        status = "ok" if proc.returncode == expected else f"FAILED (exit {proc.returncode}, expected {expected})"
        print(f"[{page}] {status} in {took:.1f} s: {run}", flush=True)
        times.append((took, f"[{page}] {run}"))
        if proc.returncode != expected:
            failures.append(f"{page}: {run}: exit {proc.returncode}\n{output[-3000:]}")
        elif run == command:
            problems, checked = check_claims(pathlib.Path(clone), words, comment)
            for c in checked:
                print(f"[{page}]   checked against its summary.json: {c}", flush=True)
            failures.extend(f"{page}: {run}: {p}" for p in problems)
    print("the longest commands:")
    for took, what in sorted(times, reverse=True)[:10]:
        print(f"{took:8.1f} s  {what}")
    print(f"{sum(t for t, _ in times):8.1f} s  all {len(times)} commands")
    return failures


def main():
    parser = argparse.ArgumentParser(description="Runs the docs' commands in a fresh clone.")
    parser.add_argument("--links-only", action="store_true")
    parser.add_argument("--keep", type=pathlib.Path, help="clone into this folder and keep it")
    parser.add_argument("--in-place", action="store_true",
                        help="run in the repository itself, which must be as a fresh clone leaves it")
    args = parser.parse_args()
    problems = check_links()
    for p in problems:
        print(f"problem: {p}")
    if args.links_only:
        sys.exit(1 if problems else 0)
    if args.in_place:
        changed = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain"],
                                 capture_output=True, text=True, check=True).stdout
        if changed.strip():
            sys.exit(f"--in-place: the repository is not as a fresh clone leaves it:\n{changed}")
        failures = run_all(ROOT)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            clone = args.keep or pathlib.Path(tmp) / "clone"
            subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
            failures = run_all(clone)
    for f in failures:
        print(f"failure: {f}")
    if problems or failures:
        sys.exit(1)
    print("every link and named file exists; every command ran")


if __name__ == "__main__":
    main()
