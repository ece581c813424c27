"""Benchmark of ``gino.estimation.banded.reweight``: re-weighting a solved problem
(data snooping) on a run the size of the 1 h 200 Hz position model.

The normal matrix is a slow random walk of ``n`` states (transition weight ``1/q``)
observed every 200 epochs (weight ``1/r``): its covariance columns reach about 11 000
epochs either way (the position model's about 17 000: 84 s at 200 Hz).  Cases:

* ``apart``: 5 one-component changes far apart (the 1 h run's snooping round);
* ``together``: 3 observations of 2 components each, 40 epochs apart (their columns
  overlap: one sweep factors each epoch once for all of them);
* ``declined``: 30 changes on a run too short for their columns (re-factor instead):
  the time until the chaining gives up.

Each case is timed best-of-R on fresh copies (CPU time of the calling thread, of the
process -- both threads -- and wall time; the machine may be shared).

Usage: ``python bench/bench_reweight.py [--epochs 720001] [--repeat 3]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from gino.estimation import banded

N_STATES = 12


def random_walk(n_ep: int, n: int, every: int, q: float = 1.5e-10, r: float = 1e-4,
                seed: int = 1):
    """``diag``, ``lower`` of ``x_{k+1} = F x_k + w`` (``F`` near the identity) with an
    observation of the whole state every ``every`` epochs."""
    rng = np.random.default_rng(seed)
    F = np.eye(n) + 0.02 / np.sqrt(n) * rng.standard_normal((n, n))
    diag = np.zeros((n_ep, n, n))
    lower = np.empty((n_ep - 1, n, n))
    lower[:] = -F / q
    diag[:-1] += F.T @ F / q
    diag[1:] += np.eye(n) / q
    diag[::every] += np.eye(n) / r
    diag[0] += np.eye(n)
    return diag, lower


def changes(rng, ks, components, n):
    """Removal of ``components`` components of a unit-weight observation at each of
    ``ks``: ``(k_obs, H, dW, e)`` as :func:`banded.reweight` takes them."""
    m = len(ks)
    H = rng.standard_normal((m, components, n))
    dW = -np.array([np.eye(components)] * m)
    return np.asarray(ks), H, dW, rng.standard_normal((m, components))


def time_case(diag0, lower0, args, repeat):
    diag, lower = np.empty_like(diag0), np.empty_like(lower0)
    best = np.full(3, np.inf)
    result = None
    for _ in range(repeat):
        np.copyto(diag, diag0)
        np.copyto(lower, lower0)
        t = (time.thread_time(), time.process_time(), time.perf_counter())
        result = banded.reweight(diag, lower, *args)
        t1 = (time.thread_time(), time.process_time(), time.perf_counter())
        best = np.minimum(best, np.subtract(t1, t))
    covered = 0 if result is None else int(np.count_nonzero(np.any(result != 0, axis=1)))
    return best, covered, result is None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--epochs", type=int, default=720_001)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    rng = np.random.default_rng(2)
    n_ep, n = a.epochs, N_STATES
    diag, lower = random_walk(n_ep, n, 200)
    banded.inband_covariance(diag, lower, banded.factor(diag, lower))
    # compile outside the timings
    banded.reweight(diag[:3000].copy(), lower[:2999].copy(),
                    *changes(rng, [1500], 1, n))
    apart = np.linspace(0.08, 0.92, 5) * n_ep
    together = n_ep // 2 + 40 * np.arange(3)
    short = min(n_ep, 60_001)
    cases = [("apart", diag, lower, changes(rng, apart.astype(int), 1, n)),
             ("together", diag, lower, changes(rng, together, 2, n)),
             ("declined", diag[:short], lower[:short - 1],
              changes(rng, (np.linspace(0.05, 0.95, 30) * short).astype(int), 1, n))]
    print(f"reweight, N = {n_ep} epochs, n = {n} states, best of {a.repeat}")
    print(f"{'case':10s} {'columns':>8s} {'epochs':>8s} {'thread s':>9s} {'process s':>10s} "
          f"{'wall s':>7s}")
    for name, d0, l0, args in cases:
        (thread, process, wall), covered, declined = time_case(d0, l0, args, a.repeat)
        n_cols = args[1].shape[0] * args[1].shape[1]
        shown = "declined" if declined else str(covered)
        print(f"{name:10s} {n_cols:8d} {shown:>8s} {thread:9.3f} {process:10.3f} {wall:7.3f}")


if __name__ == "__main__":
    main()
