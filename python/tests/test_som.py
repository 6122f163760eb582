"""NestedSom: shapes, determinism, learning the unit square, save/load, errors, the GIL."""

import threading
import time

import numpy as np
import pytest

import visuomotor as vm


def square(n=2000, seed=0):
    return np.random.default_rng(seed).random((n, 2))


def test_shapes_and_winners():
    som = vm.NestedSom({"input_dim": 3, "levels": [vm.level((2, 3), (0, 3)), vm.level((4,), (0, 3))]}, seed=2)
    assert (som.depth, som.input_dim, som.leaf_count) == (2, 3, 24)
    assert som.weights(0).shape == (6, 3) and som.weights(1).shape == (24, 3)
    X = np.random.default_rng(1).random((50, 3))
    w = som.winners(X)
    assert w.dtype == np.int64 and w.shape == (50,) and ((0 <= w) & (w < 24)).all()
    assert som.winner(X[7]) == w[7]
    path = som.winner_path(X[7])
    assert len(path) == 2 and path[0] * 4 + path[1] == w[7]
    assert len(som.quality(X)) == 2


def test_a_flat_map_learns_the_unit_square():
    X = square()
    som = vm.NestedSom.flat((10, 10), dim=2, seed=1)
    before = som.quantization_error(X)  # weights uniform in [-1, 1)^2
    som.train(X, 20_000)
    qe, te = som.quantization_error(X), som.topographic_error(X)
    assert qe < 0.05 < before, (qe, before)
    assert te < 0.05, te
    # The map spreads over the whole square.
    w = som.weights(0)
    assert w.min(axis=0).max() < 0.1 and w.max(axis=0).min() > 0.9


def test_the_same_seed_gives_the_same_map_and_another_another():
    X = square(500)
    maps = []
    for seed in (3, 3, 4):
        som = vm.NestedSom.flat((5, 5), dim=2, seed=seed)
        som.train(X, 1000)
        maps.append(som.weights(0))
    assert np.array_equal(maps[0], maps[1])
    assert not np.array_equal(maps[0], maps[2])


def test_save_and_load_keep_every_weight(tmp_path):
    X = square(300)
    som = vm.NestedSom({"input_dim": 2, "levels": [vm.level((3, 3), (0, 2)), vm.level((2, 2), (0, 2))]})
    som.train(X, 500)
    som.save(tmp_path / "som.json")
    back = vm.NestedSom.load(tmp_path / "som.json")
    for k in range(som.depth):
        assert np.array_equal(som.weights(k), back.weights(k))
    assert np.array_equal(som.winners(X), back.winners(X))


def test_a_ron_spec_and_its_errors():
    ron = """(input_dim: 2, levels: [(shape: [3], input: (start: 0, end: 2), rate: Constant(0.1),
             width: Constant(1.0), output_width: Constant(1.0))])"""
    assert vm.NestedSom(ron).leaf_count == 3
    with pytest.raises(ValueError, match=r"spec:2:"):
        vm.NestedSom("(input_dim: 2,\n levels: [(shap: [3])])")
    with pytest.raises(ValueError, match=r"levels\[0\].shape"):
        vm.NestedSom({"input_dim": 2, "levels": [vm.level((0, 3), (0, 2))]})
    with pytest.raises(ValueError, match="schedule"):
        vm.level((3,), (0, 2), rate=("cubic", 1, 2))


def test_bad_arrays_are_refused():
    som = vm.NestedSom.flat((3, 3), dim=2)
    with pytest.raises(ValueError, match="rows of 2 values"):
        som.train(np.zeros((5, 3)), 10)
    with pytest.raises(ValueError, match="not finite"):
        som.train(np.array([[0.0, np.nan]]), 10)
    with pytest.raises(ValueError, match="2 values expected"):
        som.winner([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="level 1"):
        som.weights(1)
    with pytest.raises(OSError, match="nowhere"):
        vm.NestedSom.load("/nowhere/som.json")


def test_training_releases_the_gil():
    X = square(2000)
    som = vm.NestedSom.flat((40, 40), dim=2)
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    # Long enough (some tenths of a second on a fast core) for the ticks to be counted.
    som.train(X, 200_000)
    took = time.perf_counter() - start
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < start + took]
    assert took > 0.05, took
    # Python ran beside the training: ticks all through it, not only before and after.
    assert len(during) > 10, (len(during), took)


def test_hostile_specs_are_refused_not_fatal():
    # Too large to allocate: refused with the estimate, instead of ending the process.
    with pytest.raises(ValueError, match="GiB"):
        vm.NestedSom({"input_dim": 8, "levels": [vm.level((3000, 3000), (0, 8)), vm.level((300,), (0, 8))]})
    with pytest.raises(ValueError, match="levels"):
        vm.NestedSom({"input_dim": 2, "levels": [vm.level((2,), (0, 2))] * 9})
    with pytest.raises(ValueError, match="finite"):
        vm.level((3, 3), (0, 2), rate=float("nan"))
    with pytest.raises(ValueError, match="cutoff"):
        vm.NestedSom({"input_dim": 2, "levels": [vm.level((3, 3), (0, 2))]}, cutoff=2.0)
    with pytest.raises(ValueError):
        vm.NestedSom({"input_dim": 2, "levels": [vm.level((-1, 3), (0, 2))]})
