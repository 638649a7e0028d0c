"""Time the Fang et al. (2006) Example 1 feasibility map for every relaxation.

Each relaxation is compiled once with a and b as cvxpy parameters and solved
at the 15 × 19 grid points. Target: all five within 20 s on the 2-core machine.

Run: python benchmarks/bench_fang.py
"""

import time
import warnings

from tspaper.ts import examples, lmi

warnings.filterwarnings("ignore", message="Solution may be inaccurate")


def main():
    total = 0.0
    for name in lmi.RELAXATIONS:
        t0 = time.perf_counter()
        grid = examples.feasibility_map([name])[name]
        dt = time.perf_counter() - t0
        total += dt
        print(
            f"{name:10s}: {dt:6.2f} s, {int((grid == 'certified').sum()):3d} certified, "
            f"{int((grid == 'numerical failure').sum()):2d} numerical failures "
            f"of {grid.size}"
        )
    print(f"all five relaxations: {total:6.2f} s (target <= 20 s)")


if __name__ == "__main__":
    main()
