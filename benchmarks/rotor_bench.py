"""Rotor-aerodynamics timings: median of repeated runs, ratios against a polar-lookup baseline.

    python benchmarks/rotor_bench.py [--repeat 200]

Targets (issue 2): BET 2 fans x 16 x 128 <= 1 ms; BEMT per operating point <= 2 ms.
"""

import argparse
import os
import platform

import numpy as np
from _timing import median_s

from ductuav.rotor.bemt import solve_bemt
from ductuav.rotor.bet import BladeDisk, solve_bet
from ductuav.rotor.disk import disk_grid
from ductuav.vehicle import load_vehicle


def median_ms(fn, repeat):
    return 1e3 * median_s(fn, repeat)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=200)
    n = ap.parse_args().repeat
    v = load_vehicle()
    rotor = v.rotor
    g = disk_grid(rotor.hub_radius, rotor.radius, 16, 128)
    disk = BladeDisk.build(rotor, g)
    rng = np.random.default_rng(0)
    u = rng.normal(0.0, 2.0, (2, 16, 128, 3)) + np.array([-8.0, 0.0, 5.0])
    omega = np.array([628.0, 660.0])
    spin = np.array([1, -1])
    alpha = rng.uniform(-np.pi, np.pi, 2 * 16 * 128)
    base = median_ms(lambda: rotor.polar.coefficients(alpha), n)
    bet = median_ms(lambda: solve_bet(disk, omega, spin, u), n)
    bet_tl = median_ms(lambda: solve_bet(disk, omega, spin, u, tip_loss=True), n)
    bemt = median_ms(lambda: solve_bemt(rotor, g, 628.0, 0.0, tip_loss=True), n)
    bemt_v = median_ms(lambda: solve_bemt(rotor, g, 628.0, 15.0, tip_loss=True, swirl=True), n)
    print(f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cores,"
          f" python {platform.python_version()}, numpy {np.__version__}; median of {n}")
    print(f"polar lookup, 4096 points (baseline)   {base:7.3f} ms   1.0x")
    print(f"BET 2 fans x 16 x 128                  {bet:7.3f} ms  {bet / base:5.1f}x   "
          f"(target <= 1 ms)")
    print(f"BET 2 fans x 16 x 128, tip loss        {bet_tl:7.3f} ms  {bet_tl / base:5.1f}x")
    print(f"BEMT hover, 16 annuli, tip loss        {bemt:7.3f} ms  {bemt / base:5.1f}x   "
          f"(target <= 2 ms)")
    print(f"BEMT 15 m/s climb, tip loss, swirl     {bemt_v:7.3f} ms  {bemt_v / base:5.1f}x")


if __name__ == "__main__":
    main()
