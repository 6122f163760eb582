"""Controller: a planar two-link arm learned from Python, moves, save/load, errors."""

import numpy as np
import pytest

import visuomotor as vm


def make(arm, steps=5000, seed=1):
    params = vm.controller_params(shape=(8, 8), inputs=2, initial_posture=(0.7, 1.4), steps=steps)
    return vm.Controller(params, inputs=2, joints=2, samples=arm.targets(500, seed=9), seed=seed)


def mean_error(ctl, arm, targets, corrections):
    errors = []
    for t in targets:
        _, _, last = ctl.trial(t, arm.hand, corrections)
        errors.append(np.linalg.norm(arm.hand(last) - t))
    return float(np.mean(errors))


def test_the_controller_learns_a_planar_arm(arm):
    ctl = make(arm)
    tests = arm.targets(300, seed=5)
    before = mean_error(ctl, arm, tests, 1)
    ctl.train(arm.targets(5000, seed=2), arm.hand, 5000)
    assert ctl.step == 5000
    after = mean_error(ctl, arm, tests, 1)
    reach = arm.upper + arm.fore
    assert after < 0.01 * reach < before, (after, before)
    assert mean_error(ctl, arm, tests, 3) < after


def test_gross_move_and_correction_are_the_books_moves(arm):
    ctl = make(arm, steps=2000)
    ctl.train(arm.targets(2000, seed=3), arm.hand, 2000)
    target = arm.targets(1, seed=4)[0]
    leaf, phi = ctl.gross_move(target)
    dphi = ctl.correction(leaf, target, arm.hand(phi), 1.0)
    leaf2, gross, last = ctl.trial(target, arm.hand, 1)
    assert leaf2 == leaf
    assert np.allclose(gross, phi) and np.allclose(last, phi + dphi)
    assert np.linalg.norm(arm.hand(last) - target) < np.linalg.norm(arm.hand(phi) - target)


def test_save_and_load_resume_exactly(arm, tmp_path):
    targets = arm.targets(400, seed=6)
    whole = make(arm, steps=400)
    whole.train(targets, arm.hand, 400)
    part = make(arm, steps=400)
    part.train(targets[:150], arm.hand, 150)
    part.save(tmp_path / "c.json")
    back = vm.Controller.load(tmp_path / "c.json")
    assert back.moves == part.moves == 300, "two moves a step, saved and loaded"
    back.train(targets[150:], arm.hand, 250)
    probe = arm.targets(20, seed=7)
    for t in probe:
        assert np.array_equal(whole.gross_move(t)[1], back.gross_move(t)[1])
    assert back.moves == whole.moves == 800


def test_errors_reach_python(arm):
    with pytest.raises(ValueError, match="inputs: 65 is too large"):
        vm.Controller(vm.controller_params(inputs=65), inputs=65, joints=7, samples=np.zeros((3, 65)))
    with pytest.raises(ValueError, match="params"):
        vm.Controller(dict(vm.controller_params(), steps=0), 2, 2, samples=arm.targets(10, 1))
    ctl = make(arm, steps=10)
    with pytest.raises(ValueError, match="effector returned 3 values"):
        ctl.train_step([0.5, 0.2], lambda phi: [0.0, 0.0, 0.0])

    class Unseen(Exception):
        pass

    def blind(phi):
        raise Unseen("the camera lost the hand")

    # The plant's own exception passes through.
    with pytest.raises(Unseen, match="lost the hand"):
        ctl.train_step([0.5, 0.2], blind)
    assert (8, 5) in vm.controller_dimensions() and not make(arm, steps=10).fixed_size


def test_a_controller_too_large_to_allocate_is_refused():
    with pytest.raises(ValueError, match="GiB"):
        vm.Controller(vm.controller_params(shape=(50_000, 50_000)), 2, 2, samples=np.zeros((3, 2)))
    with pytest.raises(ValueError, match="initial_posture"):
        vm.Controller(vm.controller_params(initial_posture=(0.1,)), 2, 2, samples=np.zeros((3, 2)))
