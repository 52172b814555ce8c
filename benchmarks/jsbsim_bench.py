"""Real-time factor of the exported aircraft in JSBSim vs ``ductuav simulate``, one run.

    .venv/bin/python benchmarks/jsbsim_bench.py [--duration 20] [--dt 0.005]

Hover trim on the shipped table, no inputs; the same duration and dt for every line:
JSBSim's c172x (reference), the exported aircraft (``fdm.run()`` only), and our simulator
(RK4 compiled to C, compile time excluded; and interpreted casadi). Prints the figures.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
import warnings

import numpy as np


def _rtf(duration, wall):
    return duration / wall


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--dt", type=float, default=0.005)
    args = ap.parse_args()
    import jsbsim

    from ductuav.dynamics.simulate import Simulator
    from ductuav.dynamics.trim import find_trim
    from ductuav.dynamics.vehicle_model import StaleTableWarning, load_flight_model
    from ductuav.export.jsbsim import write_aircraft
    from ductuav.export.jsbsim_fly import load_fdm, set_state
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StaleTableWarning)
        model = load_flight_model()
    n = int(round(args.duration / args.dt))
    tr = find_trim(model, 0.0)
    rows = []
    c172 = jsbsim.FGFDMExec(None)
    c172.set_debug_level(0)
    c172.set_dt(args.dt)
    out_dir = tempfile.mkdtemp(prefix="jsbsim_bench_")   # c172x's <output> CSV goes there
    c172.set_output_path(out_dir)
    c172.load_model("c172x")
    c172.disable_output()
    c172["ic/h-sl-ft"] = 3000.0
    c172["ic/vc-kts"] = 100.0
    c172.run_ic()
    t0 = time.perf_counter()
    for _ in range(n):
        c172.run()
    rows.append(("JSBSim c172x (reference)", time.perf_counter() - t0))
    shutil.rmtree(out_dir, ignore_errors=True)
    with tempfile.TemporaryDirectory() as tmp:
        write_aircraft(model, f"{tmp}/ac")
        fdm = load_fdm(f"{tmp}/ac", args.dt)
        set_state(fdm, tr.state, tr.control, rho=model.rho)
        t0 = time.perf_counter()
        for _ in range(n):
            fdm.run()
        rows.append(("JSBSim exported d1a", time.perf_counter() - t0))
    U = np.tile(tr.control, (n, 1))
    for jit, label in ((True, "ductuav simulate, compiled (jit)"),
                       (False, "ductuav simulate, casadi interpreted")):
        sim = Simulator(model, args.dt, jit=jit)
        sim.rollout(tr.state, U[:10])                 # build / compile outside the timing
        t0 = time.perf_counter()
        sim.rollout(tr.state, U)
        rows.append((label + ("" if sim.jit or not jit else " (compile failed)"),
                     time.perf_counter() - t0))
    print(f"{args.duration:g} s of hover at dt {args.dt:g} s ({n} steps)")
    ref = dict(rows)["JSBSim exported d1a"]
    for label, wall in rows:
        print(f"  {label:40s} {wall:8.3f} s wall  {_rtf(args.duration, wall):8.1f}x real time"
              f"  ({ref / wall:6.2f}x the exported d1a)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
