"""JSBSim cross-check of the exported aircraft (issue 20): trims and pitch doublets.

    python scripts/jsbsim_crosscheck.py [--table T] [--speeds 0,5,10] [--durations 5,5,3]
        [--amplitudes 2,10] [--body-lateral symmetric|table]

Exports the flight model into a temporary folder, then per speed: JSBSim's accelerations at
our trim state, and per doublet amplitude [RPM] an rpm_differential doublet (1 s from t =
1 s, dt 5 ms) over that speed's duration (10 m/s: 3 s, before the open-loop tumble, as the
test) flown by ``ductuav simulate`` and by JSBSim: max |JSBSim - ours| over the
peak response of each body rate and Euler angle. Prints the figures.
"""

from __future__ import annotations

import argparse
import tempfile
import warnings

import numpy as np

from ductuav.dynamics.vehicle_model import BODY_LATERAL


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--table")
    ap.add_argument("--speeds", default="0,5,10")
    ap.add_argument("--durations", default="5,5,3", help="[s] per speed")
    ap.add_argument("--amplitudes", default="2,10")
    ap.add_argument("--body-lateral", choices=BODY_LATERAL, default="symmetric")
    args = ap.parse_args()
    from ductuav.dynamics.simulate import Doublet, control_history, simulate
    from ductuav.dynamics.vehicle_model import StaleTableWarning, load_flight_model
    from ductuav.export.jsbsim import write_aircraft
    from ductuav.export.jsbsim_fly import check_trim, compare, fly
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StaleTableWarning)
        model = load_flight_model(args.table, body_lateral=args.body_lateral)
    keys = ("p", "q", "r", "phi", "theta", "psi", "attitude")
    with tempfile.TemporaryDirectory() as tmp:
        ac = f"{tmp}/ac"
        write_aircraft(model, ac)
        speeds = [float(x) for x in args.speeds.split(",")]
        durations = [float(x) for x in args.durations.split(",")]
        if len(durations) != len(speeds):
            ap.error(f"--durations: {len(durations)} values for {len(speeds)} speeds")
        for v, duration in zip(speeds, durations, strict=True):
            c = check_trim(model, ac, v)
            print(f"V {v:5.1f} m/s ({duration:g} s)  trim: JSBSim |du,dv,dw| max "
                  f"{c.linear_max:.2e} m/s^2, |dp,dq,dr| max {c.angular_max:.2e} rad/s^2")
            for a in (float(x) for x in args.amplitudes.split(",")):
                sig = [Doublet("rpm_differential", 1.0, a * np.pi / 30.0, 1.0)]
                sim = simulate(model, c.trim.state, c.trim.control, duration, 0.005,
                               signals=sig)
                run = fly(ac, c.trim.state, control_history(c.trim.control, sig, sim.t), 0.005,
                          rho=model.rho)
                e = compare(run, sim)
                print(f"    doublet {a:4g} RPM: error / peak " + "  ".join(
                    f"{k} {100 * e[k]:6.2f} %" for k in keys)
                    + f"   (peaks: q {e['q_peak']:.3g} rad/s, phi {e['phi_peak']:.3g} rad)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
