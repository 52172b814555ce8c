"""Timing helper shared by the benchmark scripts."""

import time

import numpy as np


def median_s(fn, repeat: int) -> float:
    """Median wall time [s] of ``repeat`` calls of ``fn`` after one warm-up call."""
    fn()
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        t.append(time.perf_counter() - t0)
    return float(np.median(t))
