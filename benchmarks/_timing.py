"""The one timing helper the benchmark scripts share."""

import time


def best_time(fn, repeat=3):
    """Smallest wall time of ``repeat`` calls of ``fn`` (s), and its last result."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out
