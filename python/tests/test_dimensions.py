"""Controllers of any signal dimension and joint count: fixed (compiled) sizes for the book's
pairs, run-time sizes for every other one, each learning a plant written in NumPy; the bounds on
the dimensions."""

import json

import numpy as np
import pytest

import visuomotor as vm
from visuomotor import _core


class SmoothPlant:
    """``v = M tanh(phi)``: a smooth, mildly nonlinear plant of 7 joints seen in 3 signals."""

    def __init__(self, inputs=3, joints=7, seed=0):
        rng = np.random.default_rng(seed)
        self.m = rng.normal(size=(inputs, joints)) / np.sqrt(joints)
        self.joints = joints

    def signal(self, phi):
        return self.m @ np.tanh(phi)

    def targets(self, n, seed):
        rng = np.random.default_rng(seed)
        return np.array([self.signal(p) for p in rng.uniform(-0.5, 0.5, (n, self.joints))])


class Chain:
    """An N-link planar arm of total length 1, base at the origin, joint 0 measured from +y and
    each further joint relative to the link before, clamped to +-pi/2 (the learner is not told);
    the signal is the hand's position (the crate's test of 50 joints, in NumPy)."""

    def __init__(self, links):
        self.links = links

    def hand(self, phi):
        angles = np.cumsum(np.clip(phi, -np.pi / 2, np.pi / 2))
        return np.array([-np.sin(angles).sum(), np.cos(angles).sum()]) / self.links

    def targets(self, n, seed):
        rng = np.random.default_rng(seed)
        return np.column_stack([rng.uniform(-0.3, 0.3, n), rng.uniform(0.74, 0.92, n)])

    def arc(self):
        """A symmetric arc with the hand at (0, 0.83)."""
        def posture(a):
            phi = np.full(self.links, a)
            phi[0] = -(self.links - 1) * a / 2
            return phi
        low, high = 0.0, np.pi / self.links
        for _ in range(60):
            mid = (low + high) / 2
            low, high = (mid, high) if self.hand(posture(mid))[1] > 0.83 else (low, mid)
        return posture((low + high) / 2)


def mean_error(ctl, signal, targets, corrections=1):
    errors = []
    for t in targets:
        _, _, last = ctl.trial(t, signal, corrections)
        errors.append(np.linalg.norm(signal(last) - t))
    return float(np.mean(errors))


def test_three_signals_and_seven_joints_learn_a_smooth_plant():
    plant = SmoothPlant()
    params = vm.controller_params(shape=(4, 4), inputs=3, initial_posture=np.zeros(7), steps=1500,
                                  output_rate=("exponential", 0.8, 0.3), width=("exponential", 2.0, 0.3),
                                  output_width=("exponential", 2.0, 0.5))
    # Redundant by four joints: the book's rule alone diverges (docs/tasks.md).
    params.update(min_dv_norm2=1e-4, dv_damping=1e-4, exploration=0.03)
    ctl = vm.Controller(params, inputs=3, joints=7, samples=plant.targets(300, seed=1), seed=2)
    assert (ctl.inputs, ctl.joints, ctl.fixed_size) == (3, 7, False)
    tests = plant.targets(100, seed=3)
    scale = float(np.mean(np.linalg.norm(tests, axis=1)))
    before = mean_error(ctl, plant.signal, tests)
    ctl.train(plant.targets(1500, seed=4), plant.signal, 1500)
    after = mean_error(ctl, plant.signal, tests)
    assert ctl.step == 1500
    # Measured over seeds 1 to 5: about 100 % of the signals' size untrained, 0.4 to 0.7 % after
    # one correction, 0.003 to 0.03 % after three.
    assert after < 0.02 * scale and before > 0.5 * scale, (after, before, scale)
    assert mean_error(ctl, plant.signal, tests, 3) < 0.2 * after
    leaf, phi = ctl.gross_move(tests[0])
    assert phi.shape == (7,) and ctl.correction(leaf, tests[0], plant.signal(phi)).shape == (7,)


def test_two_signals_and_fifty_joints_learn_a_redundant_planar_arm(tmp_path):
    chain = Chain(50)
    params = vm.controller_params(shape=(12, 4), inputs=2, initial_posture=chain.arc(), steps=2000,
                                  output_rate=("exponential", 0.8, 0.3), width=("exponential", 3.0, 0.3),
                                  output_width=("exponential", 3.0, 0.5))
    # The settings of a redundant arm (docs/tasks.md): the matrices' update skips and damps tiny
    # moves, and every corrective move explores.
    params.update(min_dv_norm2=1e-4, dv_damping=1e-4, exploration=0.03)
    ctl = vm.Controller(params, inputs=2, joints=50, samples=chain.targets(500, seed=1), seed=1)
    assert (ctl.inputs, ctl.joints, ctl.fixed_size) == (2, 50, False)
    tests = chain.targets(100, seed=7)
    before = mean_error(ctl, chain.hand, tests)
    ctl.train(chain.targets(2000, seed=2), chain.hand, 2000)
    after = mean_error(ctl, chain.hand, tests)
    # The reach is 1: untrained about 30 % of it, trained 0.06 to 0.1 % (seeds 1 to 4).
    assert before > 0.05 and after < 0.005, (before, after)
    # Saved and loaded with its run-time dimensions, exactly.
    ctl.save(tmp_path / "chain.json")
    back = vm.Controller.load(tmp_path / "chain.json")
    assert (back.inputs, back.joints, back.fixed_size) == (2, 50, False)
    for t in tests[:10]:
        assert np.array_equal(back.gross_move(t)[1], ctl.gross_move(t)[1])


def test_the_books_sizes_are_compiled_fixed_and_others_run_time():
    assert vm.controller_dimensions() == [(8, 5), (4, 3)]
    for inputs, joints in [(8, 5), (4, 3), (2, 2), (8, 6), (1, 1), (vm.MAX_INPUTS, 1), (1, vm.MAX_JOINTS)]:
        params = vm.controller_params(shape=(2, 2), inputs=inputs, initial_posture=np.zeros(joints), steps=10)
        ctl = vm.Controller(params, inputs, joints, samples=np.zeros((3, inputs)))
        assert (ctl.inputs, ctl.joints) == (inputs, joints)
        assert ctl.fixed_size == ((inputs, joints) in vm.controller_dimensions()), (inputs, joints)
        # A step of the plant v = first joint angles, padded: every path trains.
        plant = lambda phi, n=inputs: np.resize(phi, n)  # noqa: E731
        ctl.train(np.full((2, inputs), 0.1), plant, 4)
        assert ctl.step == 4


@pytest.mark.parametrize("inputs, joints, message", [
    (0, 2, "inputs: 0 must be at least 1"),
    (65, 2, "inputs: 65 is too large \\(at most 64\\)"),
    (10**12, 2, "inputs: 1000000000000 is too large"),
    (2, 0, "joints: 0 must be at least 1"),
    (2, 201, "joints: 201 is too large \\(at most 200\\)"),
    (2, 10**9, "joints: 1000000000 is too large"),
])
def test_absurd_dimensions_are_refused_naming_the_value(inputs, joints, message):
    with pytest.raises(ValueError, match=message):
        vm.Controller(vm.controller_params(), inputs, joints)


@pytest.mark.parametrize("inputs, joints, message", [
    (0, 2, "inputs: 0 is outside 1..=64"),
    (65, 2, "inputs: 65 is outside 1..=64"),
    (2**40, 2, f"inputs: {2**40} is outside 1..=64"),
    (2, 0, "joints: 0 is outside 1..=200"),
    (2, 201, "joints: 201 is outside 1..=200"),
])
def test_the_rust_layer_refuses_absurd_dimensions_too(inputs, joints, message):
    text = json.dumps(vm.controller_params())
    with pytest.raises(ValueError, match=message):
        _core.Controller(text, inputs, joints, b"", 0, "json", 0)


def test_a_saved_controller_of_absurd_dimensions_is_refused(tmp_path, arm):
    params = vm.controller_params(shape=(3, 3), steps=10)
    ctl = vm.Controller(params, 2, 2, samples=arm.targets(20, seed=1))
    ctl.save(tmp_path / "c.json")
    saved = json.loads((tmp_path / "c.json").read_text())
    for name, change, message in [("wide", dict(inputs=1000), "inputs: 1000 is outside 1..=64"),
                                  ("long", dict(joints=5000), "joints: 5000 is outside 1..=200"),
                                  ("other", dict(inputs=3, joints=7), "initial_posture")]:
        path = tmp_path / f"{name}.json"
        path.write_text(json.dumps(dict(saved, **change)))
        with pytest.raises(ValueError, match=f"{name}.json: .*{message}"):
            vm.Controller.load(path)


def test_a_dimension_mismatch_of_params_names_the_field():
    with pytest.raises(ValueError, match="initial_posture: 2 angles for an arm of 7 joints"):
        vm.Controller(vm.controller_params(inputs=3), 3, 7, samples=np.zeros((3, 3)))
    # A level that reads past the signal.
    with pytest.raises(ValueError, match="params"):
        vm.Controller(vm.controller_params(inputs=5, initial_posture=np.zeros(7)), 3, 7, samples=np.zeros((3, 3)))
