#!/usr/bin/env python3
"""MiniSom and visuomotor side by side, in one process, on the same data.

The same flat map (24 x 21 = 504 units over 8-D inputs, as chapter 12's network has 504 leaves),
the same schedules (learning rate 1 -> 0.01 and neighbourhood width 10.5 -> 0.3, both
exponential over the run, given to MiniSom as its decay functions), the same Gaussian
neighbourhood, both initialised from samples, rows visited in order. Prints the time per online
training step and per winner query of each and their ratios, and the quantisation errors after
training; then a hierarchical map of 100,000 leaves beside MiniSom's flat map of as many units.

    pip install minisom==2.3.6 && python3 python/bench/bench_minisom.py [--steps N]
"""

import argparse
import time

import numpy as np
from minisom import MiniSom

import visuomotor as vm


def timed(f, repeat=3):
    """The best of `repeat` timings of f(), in seconds."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - start)
    return best


def data(n=10_000, dim=8, seed=0):
    """Points on a curved 3-D manifold in 8-D (like chapter 12's signals: few degrees of freedom)."""
    rng = np.random.default_rng(seed)
    a, b, c = rng.uniform(-1, 1, (3, n))
    return np.column_stack([a, b, c, np.sin(2 * a), np.cos(2 * b), a * b, np.sin(c + a), b * c])


def flat(X, steps, shape=(24, 21), rate=(1.0, 0.01), width=(10.5, 0.3)):
    dim = X.shape[1]
    lr0, lr1 = rate
    s0, s1 = width
    mini = MiniSom(shape[0], shape[1], dim, sigma=s0, learning_rate=lr0, neighborhood_function="gaussian",
                   decay_function=lambda lr, t, T: lr * (lr1 / lr) ** (t / T), random_seed=1)
    # MiniSom 2.3.6 takes a function for the learning rate's decay but only a name for the
    # width's: the same exponential decay is set through its attribute.
    mini._sigma_decay_function = lambda s, t, T: s * (s1 / s) ** (t / T)
    ours = vm.NestedSom.flat(shape, dim, seed=1, rate=rate, width=width)

    def train_mini():
        mini.random_weights_init(X)
        mini.train(X, steps, random_order=False)

    def train_ours():
        ours.init_from_samples(X)
        ours.train(X, steps)

    t_mini, t_ours = timed(train_mini, 1) / steps, timed(train_ours, 3) / steps
    Q = X[:2000]
    t_wmini = timed(lambda: [mini.winner(x) for x in Q]) / len(Q)
    t_wours = timed(lambda: [ours.winner(x) for x in Q]) / len(Q)
    t_bmini = timed(lambda: np.argmin(mini._distance_from_weights(Q), axis=1)) / len(Q)
    t_bours = timed(lambda: ours.winners(Q)) / len(Q)
    qe_mini, qe_ours = mini.quantization_error(X), ours.quantization_error(X)
    print(f"flat {shape[0]}x{shape[1]} map ({shape[0] * shape[1]} units) over {dim}-D data, {steps} steps:")
    print(f"  online step:   MiniSom {1e6 * t_mini:8.2f} us   ours {1e6 * t_ours:8.2f} us   {t_mini / t_ours:6.1f}x")
    print(f"  winner query:  MiniSom {1e6 * t_wmini:8.2f} us   ours {1e6 * t_wours:8.2f} us   {t_wmini / t_wours:6.1f}x")
    print(f"  batched query: MiniSom {1e6 * t_bmini:8.2f} us   ours {1e6 * t_bours:8.2f} us   {t_bmini / t_bours:6.1f}x")
    print(f"  quantisation error: MiniSom {qe_mini:.5f}   ours {qe_ours:.5f}   ratio {qe_ours / qe_mini:.4f}")
    return {"step": t_mini / t_ours, "query": t_wmini / t_wours, "qe_ratio": qe_ours / qe_mini}


def deep(X, steps):
    """10x10 of 10x10 of 10 = 100,000 leaves, each level over the whole input."""
    dim = X.shape[1]
    spec = {"input_dim": dim, "levels": [
        vm.level((10, 10), (0, dim), ("exponential", 1.0, 0.01), ("exponential", 5.0, 0.3)),
        vm.level((10, 10), (0, dim), ("exponential", 1.0, 0.01), ("exponential", 5.0, 0.3)),
        vm.level((10,), (0, dim), ("exponential", 1.0, 0.01), ("exponential", 5.0, 0.3)),
    ]}
    results = {}
    for cutoff in (0.0, 1e-3):
        som = vm.NestedSom(spec, seed=1, cutoff=cutoff)
        som.init_from_samples(X)
        t = timed(lambda: som.train(X, steps), 1)
        results[cutoff] = t
        print(f"hierarchy 10x10 of 10x10 of 10 ({som.leaf_count} leaves), cut-off {cutoff}: "
              f"{steps} steps in {t:.2f} s, {1e6 * t / steps:.0f} us a step")
    Q = X[:2000]
    tq = timed(lambda: [som.winner(x) for x in Q]) / len(Q)
    print(f"  winner query {1e6 * tq:.2f} us (level by level: 100 + 100 + 10 distances)")
    mini = MiniSom(316, 316, dim, sigma=158, learning_rate=1.0, random_seed=1)
    mini.random_weights_init(X)
    few = 20
    tm = timed(lambda: mini.train(X[:few], few, random_order=False), 1) / few
    tmq = timed(lambda: [mini.winner(x) for x in Q[:200]], 1) / 200
    print(f"MiniSom flat 316x316 ({316 * 316} units): {1e3 * tm:.2f} ms a step, {1e3 * tmq:.2f} ms a winner query")
    print(f"  ours exact {tm / (results[0.0] / steps):.0f}x faster a step, {tmq / tq:.0f}x a query")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--deep-steps", type=int, default=5_000)
    args = parser.parse_args()
    X = data()
    r = flat(X, args.steps)
    deep(X, args.deep_steps)
    print(f"ratios: step {r['step']:.1f}x, query {r['query']:.1f}x, quantisation error {r['qe_ratio']:.4f}")


if __name__ == "__main__":
    main()
