"""Visuomotor from Python: Kohonen maps nested to any depth, local linear maps, and the
experiments of chapter 12 of Ritter, Martinetz and Schulten, *Neural Computation and
Self-Organizing Maps* (1992), on NumPy arrays.

- :class:`NestedSom`: a hierarchical self-organising map (depth 1 is a plain SOM), trained online
  on the rows of an array, with winners, per-level weights, quantisation and topographic errors,
  save and load.
- :class:`Controller`: local linear maps on a nested map, learning your plant (a Python function
  from joint angles to a sensed signal) from its own moves: gross move, corrective move, learning.
- :func:`run_experiment`: an experiment file, run as ``cargo xtask run`` runs it.

Errors are Python exceptions carrying the Rust message: ``ValueError`` for bad input (a spec or
experiment file names its line and column or the field), ``OSError`` for files, ``RuntimeError``
for a failure at run time.
"""

from __future__ import annotations

import csv
import io
import json
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from . import _core

__all__ = [
    "NestedSom",
    "Controller",
    "run_experiment",
    "level",
    "exponential",
    "linear",
    "constant",
    "controller_params",
    "controller_dimensions",
]

Schedule = Any
"""A schedule: a number (constant), ``("exponential", start, end)``, ``("linear", start, end)``,
``("constant", value)``, or the serde form ``{"Exponential": {"start": a, "end": b}}``."""


def _finite(*values: float) -> None:
    if not all(np.isfinite(float(v)) for v in values):
        raise ValueError(f"schedule values {values}: must be finite")


def exponential(start: float, end: float) -> dict:
    """The book's schedule ``start (end / start) ** (t / t_max)``."""
    _finite(start, end)
    return {"Exponential": {"start": float(start), "end": float(end)}}


def linear(start: float, end: float) -> dict:
    """``start + (end - start) t / t_max``."""
    _finite(start, end)
    return {"Linear": {"start": float(start), "end": float(end)}}


def constant(value: float) -> dict:
    """The same value throughout."""
    _finite(value)
    return {"Constant": float(value)}


def _schedule(s: Schedule) -> dict:
    if isinstance(s, Mapping):
        return dict(s)
    if isinstance(s, (int, float)):
        return constant(s)
    if isinstance(s, (tuple, list)) and s:
        kind, *args = s
        makers = {"exponential": exponential, "linear": linear, "constant": constant}
        if kind in makers:
            return makers[kind](*args)
    raise ValueError(f"schedule {s!r}: a number, ('exponential', a, b), ('linear', a, b) or ('constant', v)")


def level(
    shape: Sequence[int],
    input: tuple[int, int],
    rate: Schedule = ("exponential", 1.0, 0.01),
    width: Schedule = ("exponential", 1.5, 0.3),
    output_width: Schedule = ("exponential", 1.0, 0.3),
) -> dict:
    """One level of a hierarchy: its lattice ``shape``, the slice ``input = (start, end)`` of the
    input its weights live in, and its schedules (learning rate, neighbourhood width, and the
    output neighbourhood's width used by a :class:`Controller`)."""
    start, end = input
    return {
        "shape": [int(n) for n in shape],
        "input": {"start": int(start), "end": int(end)},
        "rate": _schedule(rate),
        "width": _schedule(width),
        "output_width": _schedule(output_width),
    }


def _spec_text(spec: Mapping | str) -> tuple[str, str]:
    if isinstance(spec, str):
        return spec, "ron"
    spec = dict(spec)
    spec["levels"] = [dict(l, **{k: _schedule(l[k]) for k in ("rate", "width", "output_width") if k in l})
                      for l in spec.get("levels", [])]
    for l in spec["levels"]:
        if isinstance(l.get("input"), (tuple, list)):
            l["input"] = {"start": int(l["input"][0]), "end": int(l["input"][1])}
    return json.dumps(spec), "json"


def _matrix(x: Any, what: str, cols: int | None = None) -> np.ndarray:
    a = np.ascontiguousarray(x, dtype=np.float64)
    if a.ndim == 1:
        a = a.reshape(1, -1) if cols is None or a.size == cols else a.reshape(-1, cols)
    if a.ndim != 2:
        raise ValueError(f"{what}: a (rows, columns) array expected, got shape {a.shape}")
    if cols is not None and a.shape[1] != cols:
        raise ValueError(f"{what}: rows of {cols} values expected, got shape {a.shape}")
    return a


def _vector(x: Any, n: int, what: str) -> bytes:
    a = np.ascontiguousarray(x, dtype=np.float64).reshape(-1)
    if a.size != n:
        raise ValueError(f"{what}: {n} values expected, got {a.size}")
    return a.tobytes()


class NestedSom:
    """A Kohonen map nested to any depth: each node of a level holds a lattice of the next, each
    level seeing its own slice of the input; winners are found level by level.

    ``spec`` is a dict ``{"input_dim": d, "levels": [level(...), ...]}`` (top level first) or the
    RON text of a ``HierarchySpec``. Weights start uniform in [-1, 1); :meth:`init_from_samples`
    and :meth:`init_uniform` set them otherwise. ``cutoff`` skips neighbourhood weights below it
    (0: exact).
    """

    def __init__(self, spec: Mapping | str, seed: int = 0, cutoff: float = 0.0, *, _core_som=None):
        if _core_som is not None:
            self._som = _core_som
            return
        text, fmt = _spec_text(spec)
        self._som = _core.NestedSom(text, fmt, seed, cutoff)

    @classmethod
    def flat(cls, shape: Sequence[int], dim: int, seed: int = 0, rate=(1.0, 0.01), width=None) -> "NestedSom":
        """A plain SOM (one level) of lattice ``shape`` over ``dim``-dimensional inputs, with the
        book's schedules: learning rate from 1 to 0.01 and neighbourhood width from half the
        longest side to 0.3, both exponential over each :meth:`train` call."""
        if width is None:
            width = (max(max(shape) / 2.0, 0.3), 0.3)
        spec = {"input_dim": int(dim),
                "levels": [level(shape, (0, dim), ("exponential", *rate), ("exponential", *width))]}
        return cls(spec, seed=seed)

    @property
    def input_dim(self) -> int:
        """Dimension of the inputs."""
        return self._som.input_dim

    @property
    def depth(self) -> int:
        """Number of levels."""
        return self._som.depth

    @property
    def leaf_count(self) -> int:
        """Number of units of the deepest level."""
        return self._som.leaf_count

    @property
    def spec(self) -> dict:
        """The hierarchy, as a dict."""
        return json.loads(self._som.spec_json())

    def weights(self, level: int) -> np.ndarray:
        """The weights of every node of ``level``, shape ``(nodes, slice length)``."""
        nodes, width = self._som.level_shape(level)
        return np.frombuffer(self._som.weights(level), dtype=np.float64).reshape(nodes, width).copy()

    def init_uniform(self, low: Sequence[float], high: Sequence[float]) -> None:
        """Every weight component ``i`` uniform in ``[low[i], high[i])``."""
        self._som.init_uniform([float(v) for v in low], [float(v) for v in high])

    def init_from_samples(self, X: Any) -> None:
        """Every node at its level's slice of a row of ``X`` drawn at random."""
        a = _matrix(X, "X", self.input_dim)
        self._som.init_from_samples(a.tobytes(), *a.shape)

    def train(self, X: Any, steps: int) -> None:
        """``steps`` online steps over the rows of ``X`` (shape ``(n, input_dim)``) in order,
        cycling; the schedules run from start to end over these steps. Releases the GIL."""
        a = _matrix(X, "X", self.input_dim)
        if steps < 0:
            raise ValueError(f"steps: {steps} must not be negative")
        self._som.train(a.tobytes(), a.shape[0], a.shape[1], int(steps))

    def winner(self, x: Any) -> int:
        """The index of the winning leaf of one input."""
        return self._som.winner(_vector(x, self.input_dim, "x"))

    def winner_path(self, x: Any) -> list[int]:
        """The winning node at each level, as its index within its lattice."""
        return self._som.winner_path(_vector(x, self.input_dim, "x"))

    def winners(self, X: Any) -> np.ndarray:
        """The winning leaf of every row of ``X``, as an int64 array. Releases the GIL."""
        a = _matrix(X, "X", self.input_dim)
        return np.frombuffer(self._som.winners(a.tobytes(), *a.shape), dtype=np.int64).copy()

    def quality(self, X: Any) -> list[dict]:
        """Per level, ``{"quantization_error": ..., "topographic_error": ...}`` over the rows of
        ``X`` (the topographic error counts a sample whose two best units of the winner's lattice
        are not lattice neighbours; diagonal ones are not neighbours)."""
        a = _matrix(X, "X", self.input_dim)
        return [{"quantization_error": q, "topographic_error": t}
                for q, t in self._som.quality(a.tobytes(), *a.shape)]

    def quantization_error(self, X: Any) -> float:
        """The deepest level's mean distance of the rows to their winners' weights."""
        return self.quality(X)[-1]["quantization_error"]

    def topographic_error(self, X: Any) -> float:
        """The deepest level's topographic error over the rows."""
        return self.quality(X)[-1]["topographic_error"]

    def save(self, path: str) -> None:
        """Writes the map (spec, cut-off, weights) as JSON."""
        self._som.save(str(path))

    @classmethod
    def load(cls, path: str, seed: int = 0) -> "NestedSom":
        """A map written by :meth:`save`."""
        return cls({}, _core_som=_core.NestedSom.load(str(path), seed))

    def __repr__(self) -> str:
        shapes = " of ".join(str(tuple(l["shape"])) for l in self.spec["levels"])
        return f"NestedSom({shapes}, input_dim={self.input_dim})"


def controller_dimensions() -> list[tuple[int, int]]:
    """The (signal dimension, joints) pairs a :class:`Controller` may have."""
    return _core.controller_dimensions()


def controller_params(
    shape: Sequence[int] = (8, 8),
    inputs: int = 2,
    initial_posture: Sequence[float] = (0.7, 1.4),
    steps: int = 5000,
    output_rate: Schedule = ("exponential", 0.9, 0.1),
    width: Schedule = ("exponential", 3.0, 0.3),
    output_width: Schedule = ("exponential", 2.0, 0.5),
) -> dict:
    """``ControllerParams`` of a one-level controller over the whole signal, as a dict to edit:
    lattice ``shape``, weights from samples, the given schedules, ``steps`` (``t_max``)."""
    lvl = level(shape, (0, inputs), ("exponential", 1.0, 0.01), width, output_width)
    lvl["init"] = "Samples"
    return {
        "network": {"levels": [lvl], "cutoff": 0.0},
        "output_rate": _schedule(output_rate),
        "delta1": 1.0,
        "min_dv_norm2": 1e-12,
        "initial_posture": [float(v) for v in initial_posture],
        "posture_noise": 0.1,
        "matrix_std": 0.1,
        "steps": int(steps),
    }


class Controller:
    """Local linear maps on a nested map (section 12.5 of the book): each leaf holds joint angles
    ``phi`` and a matrix ``A``; a target signal's winner gives the gross move
    ``phi + A (u - w)`` and corrective moves ``A (u - v)``; each training step learns from the
    plant's own moves.

    Your plant is a function ``effector(joints) -> signal`` (joint angles in, the signal your
    sensors see of the end effector out); targets are given as signals. ``params`` are
    ``ControllerParams`` as a dict (see :func:`controller_params`) or RON text; ``samples`` are
    target signals for the levels that start from samples.
    """

    def __init__(self, params: Mapping | str, inputs: int, joints: int, samples: Any = None, seed: int = 0,
                 *, _core_controller=None):
        if _core_controller is not None:
            self._c = _core_controller
            return
        if isinstance(params, str):
            text, fmt = params, "ron"
        else:
            p = json.loads(json.dumps(params))
            for l in p.get("network", {}).get("levels", []):
                for k in ("rate", "width", "output_width"):
                    if k in l:
                        l[k] = _schedule(l[k])
                if isinstance(l.get("input"), (tuple, list)):
                    l["input"] = {"start": int(l["input"][0]), "end": int(l["input"][1])}
            if "output_rate" in p:
                p["output_rate"] = _schedule(p["output_rate"])
            text, fmt = json.dumps(p), "json"
        s = np.zeros((0, inputs)) if samples is None else _matrix(samples, "samples", inputs)
        self._c = _core.Controller(text, int(inputs), int(joints), s.tobytes(), s.shape[0], fmt, int(seed))

    @property
    def inputs(self) -> int:
        """Signal dimension."""
        return self._c.inputs

    @property
    def joints(self) -> int:
        """Number of joints."""
        return self._c.joints

    @property
    def step(self) -> int:
        """Training steps taken."""
        return self._c.step

    @property
    def leaf_count(self) -> int:
        """Number of local linear maps."""
        return self._c.leaf_count

    @staticmethod
    def _effector(effector: Callable[[np.ndarray], Any], n: int) -> Callable[[list], list]:
        def call(joints: list) -> list:
            out = np.asarray(effector(np.asarray(joints, dtype=np.float64)), dtype=np.float64).reshape(-1)
            if out.size != n:
                raise ValueError(f"effector returned {out.size} values, the signal has {n}")
            return out.tolist()
        return call

    def train(self, targets: Any, effector: Callable[[np.ndarray], Any], steps: int) -> None:
        """``steps`` training steps over the rows of ``targets`` (target signals) in order,
        cycling; ``effector`` is called twice a step."""
        a = _matrix(targets, "targets", self.inputs)
        self._c.train(a.tobytes(), a.shape[0], self._effector(effector, self.inputs), int(steps))

    def train_step(self, target: Any, effector: Callable[[np.ndarray], Any]) -> int:
        """One training step on a target signal; returns the winning leaf."""
        return self._c.train_step(_vector(target, self.inputs, "target"), self._effector(effector, self.inputs))

    def gross_move(self, target: Any) -> tuple[int, np.ndarray]:
        """The winning leaf and the gross move's joint angles (12.8) for a target signal."""
        leaf, phi = self._c.gross_move(_vector(target, self.inputs, "target"))
        return leaf, np.array(phi)

    def correction(self, leaf: int, target: Any, observed: Any, gain: float = 1.0) -> np.ndarray:
        """The corrective move (12.9) of ``leaf``: ``gain A (target - observed)``."""
        return np.array(self._c.correction(int(leaf), _vector(target, self.inputs, "target"),
                                           _vector(observed, self.inputs, "observed"), float(gain)))

    def trial(self, target: Any, effector: Callable[[np.ndarray], Any], corrections: int = 1
              ) -> tuple[int, np.ndarray, np.ndarray]:
        """A trial without learning: the leaf, the gross move's joint angles and those after
        ``corrections`` corrective moves (each sensing the effector anew)."""
        leaf, gross, last = self._c.trial(_vector(target, self.inputs, "target"),
                                          self._effector(effector, self.inputs), int(corrections))
        return leaf, np.array(gross), np.array(last)

    def save(self, path: str) -> None:
        """Writes the controller (params, learner, generator) as JSON; :meth:`load` resumes it
        exactly."""
        self._c.save(str(path))

    @classmethod
    def load(cls, path: str) -> "Controller":
        """A controller written by :meth:`save`."""
        return cls({}, 0, 0, _core_controller=_core.Controller.load(str(path)))

    def __repr__(self) -> str:
        return f"Controller(inputs={self.inputs}, joints={self.joints}, leaves={self.leaf_count}, step={self.step})"


def run_experiment(path: str, seed: int | None = None, steps: int | None = None) -> tuple[dict, dict]:
    """Runs an experiment file (``configs/chapter12.ron``) as ``cargo xtask run`` does, writing
    nothing: returns the summary (the dict of ``summary.json``) and the metrics (a dict of
    arrays, one per column of ``metrics.csv``; empty fields are NaN)."""
    summary, metrics = _core.run_experiment(str(path), seed, steps)
    rows = list(csv.reader(io.StringIO(metrics)))
    header, body = rows[0], rows[1:]
    columns = {}
    for j, name in enumerate(header):
        values = [r[j] for r in body]
        kind = np.int64 if name in ("step", "failed", "world") else np.float64
        columns[name] = np.array([float(v) if v != "" else np.nan for v in values]).astype(kind) \
            if kind is np.float64 else np.array([int(v) for v in values], dtype=np.int64)
    return json.loads(summary), columns
