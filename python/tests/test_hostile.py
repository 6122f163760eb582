"""Hostile input: every bad argument is a clear exception that names it, never a crash, and the
map or controller it was given to is left as it was (a twin given only the good calls ends the
same); Ctrl-C stops long calls quickly and leaves the object usable; bad files are refused."""

import contextlib
import json
import os
import re
import signal
import threading
import time

import numpy as np
import pytest

import visuomotor as vm
from visuomotor import _core

from conftest import PlanarArm

ARM = PlanarArm()


def square(n=300, seed=0):
    return np.random.default_rng(seed).random((n, 2))


def som_pair():
    """Two maps alike: one to be attacked, one to compare with."""
    return [vm.NestedSom({"input_dim": 2, "levels": [vm.level((3, 3), (0, 2)), vm.level((2,), (0, 2))]},
                         seed=5) for _ in range(2)]


def assert_same_som(a, b):
    for k in range(a.depth):
        assert np.array_equal(a.weights(k), b.weights(k)), k


def assert_som_untouched(attacked, twin):
    """The attacked map is its twin's equal, and stays so through the same good calls."""
    assert_same_som(attacked, twin)
    X = square(200, seed=11)
    for som in (attacked, twin):
        som.init_from_samples(X)
        som.train(X, 300)
    assert_same_som(attacked, twin)
    assert np.array_equal(attacked.winners(X), twin.winners(X))


def make_controller(steps=1000, shape=(6, 6)):
    params = vm.controller_params(shape=shape, inputs=2, initial_posture=(0.7, 1.4), steps=steps)
    return vm.Controller(params, inputs=2, joints=2, samples=ARM.targets(200, seed=9), seed=1)


def assert_same_controller(a, b):
    assert a.step == b.step
    for t in ARM.targets(25, seed=7):
        assert np.array_equal(a.gross_move(t)[1], b.gross_move(t)[1])


def assert_controller_untouched(attacked, twin):
    assert_same_controller(attacked, twin)
    targets = ARM.targets(60, seed=12)
    for c in (attacked, twin):
        c.train(targets, ARM.hand, 60)
    assert_same_controller(attacked, twin)


class Calls:
    """An effector that counts its calls (the arm's hand, unless told otherwise)."""

    def __init__(self, f=ARM.hand):
        self.f, self.n = f, 0

    def __call__(self, phi):
        self.n += 1
        return self.f(phi)


@contextlib.contextmanager
def ctrl_c_after(seconds=0.3):
    """Sends SIGINT to the main thread after `seconds`; yields a dict that gets the time sent.
    After the block, checks that it ended within a second of the signal."""
    sent = {}

    def fire():
        sent["at"] = time.perf_counter()
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)

    timer = threading.Timer(seconds, fire)
    timer.start()
    try:
        yield sent
    finally:
        timer.cancel()
        timer.join()
    assert "at" in sent, "the call ended before the signal"
    late = time.perf_counter() - sent["at"]
    assert late < 1.0, f"stopped {late:.2f} s after Ctrl-C"


# ----------------------------------------------------------------------------------- arrays


def som_calls(som, X):
    """Every NestedSom method that takes rows, applied to X."""
    return {
        "train": lambda: som.train(X, 10),
        "init_from_samples": lambda: som.init_from_samples(X),
        "winners": lambda: som.winners(X),
        "quality": lambda: som.quality(X),
        "quantization_error": lambda: som.quantization_error(X),
    }


def vector_calls(som, x):
    return {
        "winner": lambda: som.winner(x),
        "winner_path": lambda: som.winner_path(x),
        "init_uniform low": lambda: som.init_uniform(x, [1.0, 1.0]),
        "init_uniform high": lambda: som.init_uniform([0.0, 0.0], x),
    }


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nan_and_infinity_are_refused_with_their_place(bad):
    som, twin = som_pair()
    X = square(20)
    X[3, 1] = bad
    for name, call in som_calls(som, X).items():
        with pytest.raises(ValueError, match=rf"X: element \(3, 1\) is {bad}, not finite"):
            call()
    x = np.array([0.5, bad])
    for name, call in vector_calls(som, x).items():
        with pytest.raises(ValueError, match=rf"element 1 is {bad}, not finite"):
            call()
    # The same reaches the Rust layer directly: it checks again.
    with pytest.raises(ValueError, match="not finite"):
        som._som.train(X.tobytes(), 20, 2, 10)
    assert_som_untouched(som, twin)

    ctl, ctwin = make_controller(), make_controller()
    T = ARM.targets(20, seed=1)
    T[5, 0] = bad
    with pytest.raises(ValueError, match=r"targets: element \(5, 0\)"):
        ctl.train(T, ARM.hand, 10)
    for call in (lambda: ctl.train_step(T[5], ARM.hand), lambda: ctl.trial(T[5], ARM.hand),
                 lambda: ctl.gross_move(T[5]), lambda: ctl.correction(0, T[5], T[0])):
        with pytest.raises(ValueError, match="target: element 0"):
            call()
    with pytest.raises(ValueError, match="observed: element 0"):
        ctl.correction(0, T[0], T[5])
    with pytest.raises(ValueError, match="gain"):
        ctl.correction(0, T[0], T[1], gain=bad)
    with pytest.raises(ValueError, match=r"samples: element \(5, 0\)"):
        vm.Controller(vm.controller_params(), 2, 2, samples=T)
    assert_controller_untouched(ctl, ctwin)


@pytest.mark.parametrize("shape, message", [
    ((20, 3), r"rows of 2 values expected, got shape \(20, 3\)"),
    ((20, 1), r"rows of 2 values expected"),
    ((20,), r"a 2-D array of shape \(rows, 2\) expected, got shape \(20,\) \(one row is"),
    ((2,), r"a 2-D array .* got shape \(2,\)"),
    ((4, 5, 2), r"a 2-D array .* got shape \(4, 5, 2\)"),
    ((), r"a 2-D array .* got shape \(\)"),
    ((20, 0), r"rows of 2 values expected"),
])
def test_wrong_shapes_are_refused(shape, message):
    som, twin = som_pair()
    X = np.full(shape, 0.5)
    for name, call in som_calls(som, X).items():
        with pytest.raises(ValueError, match="X: " + message):
            call()
    ctl, ctwin = make_controller(), make_controller()
    with pytest.raises(ValueError, match="targets: " + message):
        ctl.train(X, ARM.hand, 10)
    assert_som_untouched(som, twin)
    assert_controller_untouched(ctl, ctwin)


@pytest.mark.parametrize("x", [np.zeros((1, 2)), np.zeros((2, 1)), np.zeros(3), np.zeros(1), 0.5, [[0.1, 0.2]]])
def test_a_vector_of_the_wrong_shape_is_refused(x):
    som, twin = som_pair()
    for name, call in vector_calls(som, x).items():
        with pytest.raises(ValueError, match=r"(x|low|high): (a 1-D array of 2 values expected|2 values expected)"):
            call()
    ctl, ctwin = make_controller(), make_controller()
    for call in (lambda: ctl.train_step(x, ARM.hand), lambda: ctl.trial(x, ARM.hand),
                 lambda: ctl.gross_move(x), lambda: ctl.correction(0, x, [0.1, 0.2])):
        with pytest.raises(ValueError, match="target: "):
            call()
    assert_som_untouched(som, twin)
    assert_controller_untouched(ctl, ctwin)


@pytest.mark.parametrize("X, kind", [
    (square(20).astype(complex), "complex128"),
    (square(20).astype(object), "object"),
    (np.array([[0.1, None]] * 20, dtype=object), "object"),
    (square(20).astype(str), "<U"),
    (square(20).astype(bytes), "|S"),
    (np.zeros((20, 2), dtype="datetime64[s]"), "datetime64"),
    (np.ones((20, 2), dtype=bool), "bool"),
    ([["0.1", "0.2"]] * 20, "<U"),
    ([[0.1, None]] * 20, "object"),
])
def test_arrays_of_other_than_real_numbers_are_refused(X, kind):
    som, twin = som_pair()
    for name, call in som_calls(som, X).items():
        with pytest.raises(TypeError, match=f"X: an array of dtype {re.escape(kind)}.* is not accepted"):
            call()
    x = np.asarray(X)[0]
    for name, call in vector_calls(som, x).items():
        with pytest.raises(TypeError, match="is not accepted"):
            call()
    ctl, ctwin = make_controller(), make_controller()
    with pytest.raises(TypeError, match=f"targets: an array of dtype {re.escape(kind)}"):
        ctl.train(X, ARM.hand, 10)
    with pytest.raises(TypeError, match="target: an array of dtype"):
        ctl.train_step(x, ARM.hand)
    assert_som_untouched(som, twin)
    assert_controller_untouched(ctl, ctwin)


def test_a_ragged_list_is_refused():
    som, twin = som_pair()
    with pytest.raises(ValueError, match="X: not an array of numbers"):
        som.train([[0.1, 0.2], [0.3]], 10)
    assert_som_untouched(som, twin)


@pytest.mark.parametrize("convert", [
    lambda X: X.astype(np.int64),
    lambda X: X.astype(np.uint8),
    lambda X: X.astype(np.int64).tolist(),
    lambda X: X.astype(np.float32),
    lambda X: X.astype(">f8"),
])
def test_integer_and_other_float_arrays_are_converted_to_float64(convert):
    """Documented: any integer or float dtype is converted to float64, as NumPy converts it."""
    X = np.round(square(50) * 10)  # whole numbers: the same in every one of these dtypes
    data = convert(X)
    a, b = som_pair()
    for som, rows in ((a, data), (b, X)):
        som.init_from_samples(rows)
        som.train(rows, 200)
    assert_same_som(a, b)
    assert np.array_equal(a.winners(data), b.winners(X))
    assert a.winner(np.asarray(data)[4]) == b.winner(X[4])


def test_non_contiguous_arrays_give_the_results_of_their_contiguous_copies():
    rng = np.random.default_rng(3)
    wide = rng.random((300, 4))
    tall = rng.random((2, 300))
    for view in (wide[:, ::2], wide[::2, 1:3], tall.T, np.asfortranarray(wide[:, :2]), wide[::-1, 2:]):
        assert not view.flags.c_contiguous
        a, b = som_pair()
        for som, data in ((a, view), (b, np.ascontiguousarray(view))):
            som.init_from_samples(data)
            som.train(data, 300)
        assert_same_som(a, b)
        assert np.array_equal(a.winners(view), b.winners(view.copy()))
        assert a.quality(view) == b.quality(view.copy())
        assert a.winner(view[5]) == b.winner(view[5].copy())
    # A controller's targets and samples likewise.
    targets = np.asfortranarray(ARM.targets(100, seed=2))
    c1, c2 = make_controller(), make_controller()
    c1.train(targets, ARM.hand, 100)
    c2.train(np.ascontiguousarray(targets), ARM.hand, 100)
    assert_same_controller(c1, c2)
    strided = np.repeat(ARM.targets(50, seed=2), 2, axis=1)[:, ::2]
    assert c1.gross_move(strided[3])[0] == c2.gross_move(strided[3].copy())[0]


def test_zero_rows_are_refused():
    som, twin = som_pair()
    empty = np.zeros((0, 2))
    for name, call in som_calls(som, empty).items():
        with pytest.raises(ValueError, match=r"X: no rows"):
            call()
    with pytest.raises(ValueError, match="data: no rows"):
        som._som.quality(b"", 0, 2)
    with pytest.raises(ValueError, match="no rows"):
        som._som.train(b"", 0, 2, 10)
    ctl, ctwin = make_controller(), make_controller()
    with pytest.raises(ValueError, match="targets: no rows"):
        ctl.train(empty, ARM.hand, 10)
    with pytest.raises(ValueError, match="samples: a level starts from samples, and none are given"):
        vm.Controller(vm.controller_params(), 2, 2, samples=empty)
    assert_som_untouched(som, twin)
    assert_controller_untouched(ctl, ctwin)


# ------------------------------------------------------------------------------------ steps


BAD_STEPS = [
    (0, ValueError, "steps: 0 must be at least 1"),
    (-1, ValueError, "steps: -1 must be at least 1"),
    (-(10**15), ValueError, "must be at least 1"),
    (10**15, ValueError, r"steps: 1000000000000000 steps are estimated to take .* more than the limit of 60"),
    (2**64, ValueError, "steps: .* is too large"),
    (10**30, ValueError, "steps: .* is too large"),
    (1.5, TypeError, "steps: an integer expected, got float"),
    (1e3, TypeError, "steps: an integer expected, got float"),
    ("10", TypeError, "steps: an integer expected, got str"),
    (None, TypeError, "steps: an integer expected"),
    (True, TypeError, "steps: an integer expected"),
]


@pytest.mark.parametrize("steps, error, message", BAD_STEPS)
def test_bad_steps_are_refused_before_any_work(steps, error, message):
    som, twin = som_pair()
    start = time.perf_counter()
    with pytest.raises(error, match=message):
        som.train(square(), steps)
    ctl, ctwin = make_controller(), make_controller()
    plant = Calls()
    with pytest.raises(error, match=message):
        ctl.train(ARM.targets(20, seed=3), plant, steps)
    assert time.perf_counter() - start < 1.0
    assert plant.n == 0, "the effector was called before the steps were refused"
    assert_som_untouched(som, twin)
    assert_controller_untouched(ctl, ctwin)


def test_the_rust_layer_bounds_steps_too():
    som, twin = som_pair()
    X = square()
    with pytest.raises(ValueError, match="steps: must be at least 1"):
        som._som.train(X.tobytes(), 300, 2, 0)
    with pytest.raises(ValueError, match="steps: 1000000000000000 steps are estimated"):
        som._som.train(X.tobytes(), 300, 2, 10**15)
    with pytest.raises(OverflowError):
        som._som.train(X.tobytes(), 300, 2, -1)
    ctl = make_controller()
    with pytest.raises(ValueError, match="steps: must be at least 1"):
        ctl._c.train(X.tobytes(), 300, list, 0)
    assert_som_untouched(som, twin)


def test_numpy_integers_are_steps_and_the_budget_is_checked():
    som, twin = som_pair()
    som.train(square(), np.int64(300))
    twin.train(square(), 300)
    assert_same_som(som, twin)
    for budget, error in ((float("nan"), ValueError), (-1.0, ValueError), (0.0, ValueError),
                          (float("inf"), ValueError), ("60", TypeError), (None, None)):
        if error is None:
            som.train(square(), 10, time_budget=budget)
            continue
        with pytest.raises(error, match="time_budget"):
            som.train(square(), 10, time_budget=budget)
        with pytest.raises(error, match="time_budget"):
            make_controller().train(ARM.targets(5, seed=1), ARM.hand, 5, time_budget=budget)
    # 10 million steps of this map fit 60 s by the estimate, not 1 s.
    with pytest.raises(ValueError, match=r"steps: 10000000 steps are estimated .* limit of 1 s"):
        som.train(square(), 10**7, time_budget=1.0)


def test_run_experiment_refuses_bad_steps_seeds_and_budgets(root):
    config = root / "configs/chapter12.ron"
    with pytest.raises(ValueError, match="steps: 0 must be at least 1"):
        vm.run_experiment(config, steps=0)
    with pytest.raises(ValueError, match="steps: -5 must be at least 1"):
        vm.run_experiment(config, steps=-5)
    with pytest.raises(ValueError, match=r"steps: the experiment is estimated to (take|need) "):
        vm.run_experiment(config, steps=10**15)
    with pytest.raises(TypeError, match="steps: an integer expected"):
        vm.run_experiment(config, steps=2.5)
    with pytest.raises(ValueError, match="seed: -1 must be at least 0"):
        vm.run_experiment(config, seed=-1)
    with pytest.raises(ValueError, match="time_budget"):
        vm.run_experiment(config, steps=10, time_budget=float("nan"))
    with pytest.raises(ValueError, match="steps: must be at least 1"):
        _core.run_experiment(str(config), None, 0)


def test_other_counts_and_indices_are_checked():
    som, twin = som_pair()
    with pytest.raises(ValueError, match="level: -1 must be at least 0"):
        som.weights(-1)
    with pytest.raises(ValueError, match="level 7: the map has 2 levels"):
        som.weights(7)
    with pytest.raises(ValueError, match="seed: -3 must be at least 0"):
        vm.NestedSom.flat((3, 3), dim=2, seed=-3)
    with pytest.raises(TypeError, match="spec: a dict or the RON text"):
        vm.NestedSom(42)
    ctl, ctwin = make_controller(), make_controller()
    target = ARM.targets(1, seed=4)[0]
    with pytest.raises(ValueError, match="leaf: -1 must be at least 0"):
        ctl.correction(-1, target, target)
    with pytest.raises(ValueError, match=f"leaf {ctl.leaf_count}: the map has {ctl.leaf_count} leaves"):
        ctl.correction(ctl.leaf_count, target, target)
    plant = Calls()
    with pytest.raises(ValueError, match="corrections: 1001 is too large"):
        ctl.trial(target, plant, corrections=1001)
    with pytest.raises(ValueError, match="corrections: -1 must be at least 0"):
        ctl.trial(target, plant, corrections=-1)
    with pytest.raises(ValueError, match="corrections: 5000 is more than the limit of 1000"):
        ctl._c.trial(np.asarray(target).tobytes(), plant, 5000)
    assert plant.n == 0
    with pytest.raises(ValueError, match="inputs: 0 must be at least 1"):
        vm.Controller(vm.controller_params(), 0, 2)
    assert_som_untouched(som, twin)
    assert_controller_untouched(ctl, ctwin)


# ------------------------------------------------------------------------------------ plants


class Unseen(Exception):
    pass


def test_a_plant_that_raises_has_its_exception_propagate_and_nothing_learned():
    ctl, twin = make_controller(), make_controller()
    targets = ARM.targets(30, seed=3)

    def blind(phi):
        raise Unseen("the camera lost the hand")

    for call in (lambda: ctl.train(targets, blind, 30), lambda: ctl.train_step(targets[0], blind),
                 lambda: ctl.trial(targets[0], blind, 3)):
        with pytest.raises(Unseen, match="lost the hand") as info:
            call()
        assert type(info.value) is Unseen
    assert ctl.step == 0
    assert_controller_untouched(ctl, twin)


def test_a_plant_that_fails_mid_training_keeps_the_steps_done_before():
    ctl, twin = make_controller(), make_controller()
    targets = ARM.targets(30, seed=3)
    calls = {"n": 0}

    def tiring(phi):
        calls["n"] += 1
        if calls["n"] == 9:  # two calls a step: steps 0-3 done, step 4 fails
            raise Unseen("tired")
        return ARM.hand(phi)

    with pytest.raises(Unseen):
        ctl.train(targets, tiring, 30)
    assert ctl.step == 4
    twin.train(targets, ARM.hand, 4)
    assert_controller_untouched(ctl, twin)


@pytest.mark.parametrize("returned, error, message", [
    ([0.1], ValueError, "effector returned 1 values, the signal has 2"),
    ([0.1, 0.2, 0.3], ValueError, "effector returned 3 values, the signal has 2"),
    ([], ValueError, "effector returned 0 values"),
    ([np.nan, 0.2], ValueError, r"effector returned \[nan, 0\.2\] for joints .*: not finite"),
    ([0.1, np.inf], ValueError, "not finite"),
    ([-np.inf, np.inf], ValueError, "not finite"),
    (None, TypeError, "effector returned NoneType None, not a sequence of 2 real numbers"),
    (0.5, TypeError, "effector returned float 0.5, not a sequence"),
    ("ab", TypeError, "effector returned str 'ab', not a sequence"),
    ({"x": 1.0, "y": 2.0}, TypeError, "effector returned dict"),
    (object(), TypeError, "effector returned object"),
    ([0.1, "x"], TypeError, "not a sequence of 2 real numbers"),
    ([0.1, 1j], TypeError, "not a sequence of 2 real numbers"),
    ([[0.1], [0.2]], ValueError, r"effector returned an array of shape \(2, 1\), not 2 values"),
])
def test_a_plant_that_returns_a_bad_signal_is_refused(returned, error, message):
    ctl, twin = make_controller(), make_controller()
    targets = ARM.targets(30, seed=3)
    bad = lambda phi: returned  # noqa: E731
    for call in (lambda: ctl.train(targets, bad, 30), lambda: ctl.train_step(targets[0], bad),
                 lambda: ctl.trial(targets[0], bad, 2)):
        with pytest.raises(error, match=message):
            call()
    assert_controller_untouched(ctl, twin)


def test_the_rust_layer_checks_a_plants_signal_too():
    ctl, twin = make_controller(), make_controller()
    target = ARM.targets(1, seed=3)[0].tobytes()
    with pytest.raises(ValueError, match=r"effector returned \[NaN, 0\.5\] for joints .*: not finite"):
        ctl._c.train_step(target, lambda joints: [float("nan"), 0.5])
    with pytest.raises(ValueError, match="effector returned 3 values"):
        ctl._c.train_step(target, lambda joints: [0.1, 0.2, 0.3])
    with pytest.raises(TypeError):
        ctl._c.train_step(target, lambda joints: "ab")
    with pytest.raises(TypeError, match="effector: a function"):
        ctl.train_step(ARM.targets(1, seed=3)[0], "not a function")
    with pytest.raises(TypeError):
        ctl._c.train_step(target, "not a function")
    assert_controller_untouched(ctl, twin)


def test_a_plant_that_uses_its_own_controller_is_refused_not_fatal():
    ctl, twin = make_controller(), make_controller()
    target = ARM.targets(1, seed=3)[0]

    def meddling(phi):
        ctl.train_step(target, ARM.hand)  # the controller is busy with this very step
        return ARM.hand(phi)

    with pytest.raises(RuntimeError, match="[Bb]orrow"):
        ctl.train_step(target, meddling)
    assert_controller_untouched(ctl, twin)


def test_a_plant_that_takes_seconds_a_call_can_be_interrupted():
    ctl, twin = make_controller(), make_controller()
    targets = ARM.targets(30, seed=3)

    def slow(phi):
        time.sleep(10)
        return ARM.hand(phi)

    for call in (lambda: ctl.train(targets, slow, 30), lambda: ctl.train_step(targets[0], slow),
                 lambda: ctl.trial(targets[0], slow)):
        with ctrl_c_after(0.3):
            with pytest.raises(KeyboardInterrupt):
                call()
    assert ctl.step == 0
    assert_controller_untouched(ctl, twin)


# ------------------------------------------------------------------------------------ Ctrl-C


def test_ctrl_c_stops_a_long_nested_som_train_and_keeps_its_steps():
    som = vm.NestedSom.flat((20, 20), dim=2, seed=1)
    X = square(2000)
    before = som.weights(0)
    start = time.perf_counter()
    # Refused by the default budget, started with a larger one: it would take minutes.
    with pytest.raises(ValueError, match="steps"):
        som.train(X, 10**8)
    with ctrl_c_after(0.3):
        with pytest.raises(KeyboardInterrupt):
            som.train(X, 10**8, time_budget=1e5)
    assert time.perf_counter() - start < 2.0
    # The steps done are kept, and the map works on.
    after = som.weights(0)
    assert np.isfinite(after).all() and not np.array_equal(before, after)
    som.train(X, 5000)
    assert som.quantization_error(X) < 0.1
    w = som.winners(X)
    assert ((0 <= w) & (w < som.leaf_count)).all()


def test_ctrl_c_stops_a_long_controller_train_and_keeps_its_steps():
    ctl = make_controller(steps=10**6)
    targets = ARM.targets(500, seed=3)
    with ctrl_c_after(0.3):
        with pytest.raises(KeyboardInterrupt):
            ctl.train(targets, ARM.hand, 10**6)
    done = ctl.step
    assert 0 < done < 10**6
    # Exactly the steps done are kept: a twin trained that many steps is its equal.
    twin = make_controller(steps=10**6)
    twin.train(targets, ARM.hand, done)
    assert_controller_untouched(ctl, twin)


def test_ctrl_c_stops_a_controller_whose_plant_never_runs_python_code():
    # A built-in as the plant (the identity: the signal is the joint angles) runs no Python
    # bytecode, so only the training loop's own check can see the signal.
    ctl = make_controller(steps=10**7)
    targets = ARM.targets(500, seed=3)
    with ctrl_c_after(0.3):
        with pytest.raises(KeyboardInterrupt):
            ctl._c.train(targets.tobytes(), 500, list, 10**7, None)
    done = ctl.step
    assert 0 < done < 10**7
    twin = make_controller(steps=10**7)
    twin._c.train(targets.tobytes(), 500, list, done, None)
    assert_same_controller(ctl, twin)


def test_ctrl_c_stops_run_experiment(root):
    start = time.perf_counter()
    with ctrl_c_after(0.3):
        with pytest.raises(KeyboardInterrupt):
            vm.run_experiment(root / "configs/chapter12.ron", seed=2, steps=500_000)
    assert time.perf_counter() - start < 2.0
    summary, metrics = vm.run_experiment(root / "configs/chapter12.ron", seed=2, steps=200)
    assert metrics["step"][-1] == 200


# ------------------------------------------------------------------------------------ files


@pytest.fixture
def saved_som(tmp_path):
    som = vm.NestedSom({"input_dim": 2, "levels": [vm.level((3, 3), (0, 2)), vm.level((2,), (0, 2))]}, seed=3)
    som.train(square(), 300)
    path = tmp_path / "som.json"
    som.save(path)
    return som, path


@pytest.fixture
def saved_controller(tmp_path):
    ctl = make_controller()
    ctl.train(ARM.targets(50, seed=3), ARM.hand, 50)
    path = tmp_path / "controller.json"
    ctl.save(path)
    return ctl, path


def bad_files(tmp_path, good):
    """Files that are not what `good` (a saved file) is, each with what its error says."""
    text = good.read_text()
    saved = json.loads(text)
    files = {}

    def write(name, content, error, message):
        path = tmp_path / name
        (path.write_bytes if isinstance(content, bytes) else path.write_text)(content)
        files[name] = (path, error, message)

    write("empty.json", "", ValueError, r"empty.json:1:0: EOF while parsing")
    write("truncated.json", text[: len(text) // 2], ValueError, r"truncated.json:1:\d+: EOF while parsing")
    write("cut.json", text[:-1], ValueError, r"cut.json:1:\d+: EOF")
    write("binary.json", b"\xff\xfe\x00garbage" * 10, ValueError, "binary.json: not UTF-8 text")
    write("list.json", "[]", ValueError, r"list.json:1:\d+: invalid (type|length)")
    write("object.json", "{}", ValueError, "object.json:1:2: missing field")
    write("deep.json", "[" * 100_000, ValueError, r"deep.json:1:\d+: ")
    write("deep_field.json", '{"x": ' + "[" * 100_000, ValueError, r"deep_field.json:1:\d+: ")
    write("nan.json", text.replace("[[", "[[NaN,", 1), ValueError, r"nan.json:1:\d+: expected value")
    write("huge_number.json", text.replace("[[", "[[1e999,", 1), ValueError, "huge_number.json:.*number out of range")
    write("version.json", text.replace('"format_version":1', '"format_version":99', 1), ValueError, "99")
    write("extra.json", text[:-1] + ',"extra":1}', ValueError, "unknown field `extra`")
    files["missing.json"] = (tmp_path / "missing.json", FileNotFoundError, "No such file or directory")
    files["folder"] = (tmp_path, OSError, "not a regular file")
    files["device"] = (os.devnull, OSError, "not a regular file")
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)  # opening it to read would wait for a writer for ever
    files["fifo"] = (fifo, OSError, "not a regular file")
    return files, saved


def test_a_bad_map_file_is_refused(tmp_path, saved_som):
    som, good = saved_som
    files, saved = bad_files(tmp_path, good)
    # A map far too large to allocate, though its file is short: refused with its estimate.
    huge = dict(saved, spec=dict(saved["spec"], levels=[dict(saved["spec"]["levels"][0], shape=[100_000, 100_000])]))
    (tmp_path / "huge.json").write_text(json.dumps(huge))
    files["huge"] = (tmp_path / "huge.json", ValueError, "GiB")
    short = dict(saved, weights=[saved["weights"][0][:-1], saved["weights"][1]])
    (tmp_path / "short.json").write_text(json.dumps(short))
    files["short"] = (tmp_path / "short.json", ValueError, r"weights\[0\]: 17 values, expected 18")
    for name, (path, error, message) in files.items():
        start = time.perf_counter()
        with pytest.raises(error, match=message) as info:
            vm.NestedSom.load(path)
        assert time.perf_counter() - start < 1.0, name
        if not name.startswith("deep"):
            assert str(os.path.basename(path)) in str(info.value) or name == "device", (name, info.value)
    assert isinstance(pytest.raises(FileNotFoundError, vm.NestedSom.load, tmp_path / "missing.json").value.filename, str)
    with pytest.raises(TypeError, match="path: a str or os.PathLike"):
        vm.NestedSom.load(42)
    # The good file still loads, whole.
    assert_same_som(vm.NestedSom.load(good), som)


def test_a_bad_controller_file_is_refused(tmp_path, saved_controller):
    ctl, good = saved_controller
    files, saved = bad_files(tmp_path, good)
    # The learner's network (allocated while the file is read) far too large: refused first.
    spec = saved["learner"]["som"]["spec"]
    huge = json.loads(json.dumps(saved))
    huge["learner"]["som"]["spec"] = dict(spec, levels=[dict(spec["levels"][0], shape=[100_000, 100_000])])
    (tmp_path / "huge.json").write_text(json.dumps(huge))
    files["huge"] = (tmp_path / "huge.json", ValueError, "GiB")
    # Dimensions the saved state does not fit, and dimensions no controller may have.
    other = dict(saved, inputs=7, joints=7)
    (tmp_path / "other.json").write_text(json.dumps(other))
    files["other"] = (tmp_path / "other.json", ValueError, "other.json: .*initial_posture")
    wide = dict(saved, inputs=10**15)
    (tmp_path / "wide.json").write_text(json.dumps(wide))
    files["wide"] = (tmp_path / "wide.json", ValueError, "wide.json: .*inputs: 1000000000000000 is outside")
    mismatch = json.loads(json.dumps(saved))
    mismatch["learner"]["phi"] = mismatch["learner"]["phi"][:-1]
    (tmp_path / "mismatch.json").write_text(json.dumps(mismatch))
    files["mismatch"] = (tmp_path / "mismatch.json", ValueError, "mismatch.json: .*outputs")
    for name, (path, error, message) in files.items():
        start = time.perf_counter()
        with pytest.raises(error, match=message):
            vm.Controller.load(path)
        assert time.perf_counter() - start < 1.0, name
    assert_same_controller(vm.Controller.load(good), ctl)


def test_a_bad_experiment_path_is_refused(tmp_path, root):
    fifo = tmp_path / "fifo.ron"
    os.mkfifo(fifo)
    for path in (fifo, os.devnull, tmp_path):
        with pytest.raises(OSError, match="not a regular file"):
            vm.run_experiment(path)
    with pytest.raises(FileNotFoundError):
        vm.run_experiment(tmp_path / "missing.ron")
    binary = tmp_path / "binary.ron"
    binary.write_bytes(b"\xff\xfe(name: 1)")
    with pytest.raises(ValueError):
        vm.run_experiment(binary)
    truncated = tmp_path / "truncated.ron"
    text = (root / "configs/chapter12.ron").read_text()
    truncated.write_text(text[: len(text) // 2])
    with pytest.raises(ValueError, match=r"truncated.ron:\d+:\d+"):
        vm.run_experiment(truncated)
