"""Rotor-aerodynamics timings: median of repeated runs, ratios against a polar-lookup baseline.

    python benchmarks/rotor_bench.py [--repeat 200]

Targets (issue 2): BET 2 fans x 16 x 128 <= 1 ms; BEMT per operating point <= 2 ms.
"""

import argparse
import dataclasses
import os
import platform

import numpy as np
from _timing import median_s

from ductuav.airfoil import load_polar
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
    multi = dataclasses.replace(rotor, polar=load_polar("goe527_multi_re", rotor.aspect_ratio))
    re = rng.uniform(2e4, 3e5, alpha.size)
    base_re = median_ms(lambda: multi.polar.coefficients(alpha, re), n)
    disk_re = BladeDisk.build(multi, g)
    bet_re = median_ms(lambda: solve_bet(disk_re, omega, spin, u), n)
    bemt_re = median_ms(lambda: solve_bemt(multi, g, 628.0, 0.0, tip_loss=True), n)
    print(f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cores,"
          f" python {platform.python_version()}, numpy {np.__version__}; median of {n}")
    print(f"polar lookup, 4096 points (baseline)   {base:7.3f} ms   1.0x")
    print(f"BET 2 fans x 16 x 128                  {bet:7.3f} ms  {bet / base:5.1f}x   "
          f"(target <= 1 ms)")
    print(f"BET 2 fans x 16 x 128, tip loss        {bet_tl:7.3f} ms  {bet_tl / base:5.1f}x")
    print(f"BEMT hover, 16 annuli, tip loss        {bemt:7.3f} ms  {bemt / base:5.1f}x   "
          f"(target <= 2 ms)")
    print(f"BEMT 15 m/s climb, tip loss, swirl     {bemt_v:7.3f} ms  {bemt_v / base:5.1f}x")
    print(f"multi-Re polar lookup (14 Re), 4096    {base_re:7.3f} ms  {base_re / base:5.1f}x")
    print(f"BET 2 fans x 16 x 128, multi-Re polar  {bet_re:7.3f} ms  {bet_re / base:5.1f}x")
    print(f"BEMT hover, tip loss, multi-Re polar   {bemt_re:7.3f} ms  {bemt_re / base:5.1f}x")


if __name__ == "__main__":
    main()
