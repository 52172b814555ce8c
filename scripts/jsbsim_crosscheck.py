"""JSBSim cross-check of the exported aircraft (issue 20): trims and pitch doublets.

    python scripts/jsbsim_crosscheck.py [--table T] [--speeds 0,5,10] [--amplitudes 2,10]

Exports the flight model into a temporary folder, then per speed: JSBSim's accelerations at
our trim state, and per doublet amplitude [RPM] a 5 s rpm_differential doublet (1 s from
t = 1 s, dt 5 ms) flown by ``ductuav simulate`` and by JSBSim: max |JSBSim - ours| over the
peak response of each body rate and Euler angle. Prints the figures.
"""

from __future__ import annotations

import argparse
import tempfile
import warnings

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--table")
    ap.add_argument("--speeds", default="0,5,10")
    ap.add_argument("--amplitudes", default="2,10")
    args = ap.parse_args()
    from ductuav.dynamics.simulate import Doublet, control_history, simulate
    from ductuav.dynamics.vehicle_model import StaleTableWarning, load_flight_model
    from ductuav.export.jsbsim import write_aircraft
    from ductuav.export.jsbsim_fly import check_trim, compare, fly
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StaleTableWarning)
        model = load_flight_model(args.table)
    keys = ("p", "q", "r", "phi", "theta", "psi", "attitude")
    with tempfile.TemporaryDirectory() as tmp:
        ac = f"{tmp}/ac"
        write_aircraft(model, ac)
        for v in (float(x) for x in args.speeds.split(",")):
            c = check_trim(model, ac, v)
            print(f"V {v:5.1f} m/s  trim: JSBSim |du,dv,dw| max {c.linear_max:.2e} m/s^2, "
                  f"|dp,dq,dr| max {c.angular_max:.2e} rad/s^2")
            for a in (float(x) for x in args.amplitudes.split(",")):
                sig = [Doublet("rpm_differential", 1.0, a * np.pi / 30.0, 1.0)]
                sim = simulate(model, c.trim.state, c.trim.control, 5.0, 0.005, signals=sig)
                run = fly(ac, c.trim.state, control_history(c.trim.control, sig, sim.t), 0.005,
                          rho=model.rho)
                e = compare(run, sim)
                print(f"    doublet {a:4g} RPM: error / peak " + "  ".join(
                    f"{k} {100 * e[k]:6.2f} %" for k in keys)
                    + f"   (peaks: q {e['q_peak']:.3g} rad/s, phi {e['phi_peak']:.3g} rad)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
