"""Coupled model vs the thesis (Halwick 2012, ch. 3.1 and 5.2-5.4) and the experiment.

    python scripts/validate_coupled.py [--grid coarse] [--tunnel] [--no-wall-ghosts]
        [--patch-ratio 3] [--window 80] [--core] [--workers 2] [--out docs/validation_coupled.md]

Runs the D1A at the thesis's conditions (0 deg AoA): hover at 6000 and 10,000 RPM; 6.1, 10.7
and 18.3 m/s at 6000 and 8000 RPM; the NACA 4412 polar at 6.1 and 18.3 m/s; and the thesis's
uniform 5.39 N momentum-source disk. Writes a Markdown table with errors and trend checks.
Targets are measurements and the thesis's results, never fitted constants.

``--tunnel``: the edgewise cases run between the slip walls of the Hammond test section
(60.9 x 91.4 cm), where the measurements were taken and the thesis's CFD domain ended (ch.
2.2); hover stays in free air (the hover lift was measured out of ground effect).
``--no-wall-ghosts``: every case on the plain staircase (``CaseSettings.wall_ghosts``, on by
default since session 13; ``docs/flow_walls.md`` item 8).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from ductuav.airfoil import load_polar
from ductuav.coupling.case import CaseSettings, solve_case
from ductuav.flow.solver import DEFAULT_THREADS
from ductuav.references import reference
from ductuav.rotor.disk import disk_grid
from ductuav.vehicle import load_vehicle

EXP_HOVER = {rpm: reference(f"hover_lift_{rpm}_rpm").value for rpm in (6000, 10000)}  # [N]
THESIS_COUPLED_6000 = reference("coupled_hover_lift_6000_rpm").value  # [N]
SPEEDS = (6.1, 10.7, 18.3)


def blade_flow(res, vehicle) -> list[dict]:
    """Per fan: the largest blade AoA on the advancing half (psi 0-180 deg, psi from the rear
    in the sense of rotation), the smallest on the retreating half inside r < R/2, and the
    share of disk points with reversed (upward) axial inflow."""
    r = vehicle.rotor
    nr, npsi = res.blade_alpha.shape[-2:]
    g = disk_grid(r.hub_radius, r.radius, nr, npsi)
    adv, inner = g.psi < np.pi, g.r < 0.5 * r.radius
    a = np.degrees(res.blade_alpha)
    return [{"alpha_adv_max_deg": float(a[f][:, adv].max()),
             "alpha_ret_hub_min_deg": float(a[f][inner][:, ~adv].min()),
             "reversed_share": float(np.mean(res.inflow_b[f][..., 2] < 0.0))}
            for f in range(a.shape[0])]


def run(vehicle, rpm, V, settings, label, warm=None, threads=DEFAULT_THREADS):
    t0 = time.perf_counter()
    res, state = solve_case(vehicle, rpm, rpm, V, 0.0, settings, warm_state=warm,
                            threads=threads)
    print(f"  {label:28s} lift {res.lift:7.2f} N  drag {res.drag:6.2f} N  thrust "
          f"{res.thrust[0]:5.2f}/{res.thrust[1]:5.2f} N  share {res.duct_share:+.2f}  "
          f"conv {res.converged}  {time.perf_counter() - t0:5.0f} s", flush=True)
    return res, state


def polar_trends(rows, L6, yn) -> list[str]:
    """The trend rows of the NACA 4412 and uniform-disk cases."""
    Lu = [rows[("uniform", V)].lift for V in SPEEDS]
    r41 = [rows[("4412", V)].lift / rows[("bet", 6000, V)].lift - 1 for V in (6.1, 18.3)]
    return [
        f"| NACA 4412 lift vs GOE 527 blend | +28 % (6.1), +45 % (18.3) | "
        f"{r41[0]:+.0%}, {r41[1]:+.0%} | {yn(0.1 < r41[0] < 0.5 and 0.2 < r41[1] < 0.7)} |",
        "| uniform 5.39 N disk: lift levels off or falls at top speed | yes | "
        + " -> ".join(f"{x:.2f}" for x in Lu) + f" N | {yn(Lu[2] - Lu[1] < L6[2] - L6[1])} |"]


def run_chain(chain, threads):
    """Solve one chain of cases, each from the last one's state: [(key, CaseResult)]."""
    v, warm, out = load_vehicle(), None, []
    for key, polar, rpm, V, settings, label in chain:
        veh = v
        if polar is not None:
            p = load_polar(polar, aspect_ratio=v.rotor.aspect_ratio)
            veh = dataclasses.replace(v, rotor=dataclasses.replace(v.rotor, polar=p))
        res, warm = run(veh, rpm, V, settings, label, warm, threads)
        out.append((key, res))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--grid", default="coarse")
    ap.add_argument("--out", default="docs/validation_coupled.md")
    ap.add_argument("--max-updates", type=int, default=150)
    ap.add_argument("--tunnel", action="store_true", help="edgewise cases in the test section")
    ap.add_argument("--wall-ghosts", action=argparse.BooleanOptionalAction, default=True,
                    help="slip-wall ghosts in the advection (CaseSettings.wall_ghosts; default "
                         "on, --no-wall-ghosts for the plain staircase)")
    ap.add_argument("--patch-ratio", type=int, default=1,
                    help="a patch of h / N cells over the vehicle (CaseSettings.patch_ratio; "
                         "default 1, none)")
    ap.add_argument("--window", type=int, default=20,
                    help="updates averaged and compared for convergence (CaseSettings.window; "
                         "an unsteady patched case wants whole periods of its lift)")
    ap.add_argument("--core", action="store_true",
                    help="hover and the BET edgewise rows only (no NACA 4412, no uniform disk)")
    ap.add_argument("--workers", type=int, default=1,
                    help="processes, one thread each (the independent case chains)")
    args = ap.parse_args(argv)
    v = load_vehicle()
    s_hover = CaseSettings.for_grid(args.grid, max_updates=args.max_updates,
                                    wall_ghosts=args.wall_ghosts, patch_ratio=args.patch_ratio,
                                    window=args.window)
    s = dataclasses.replace(s_hover, domain="tunnel" if args.tunnel else "free")
    su = dataclasses.replace(s, rotor_model="uniform", uniform_thrust=5.39)
    t_all = time.perf_counter()
    patch = f" + a {s.h * 1000 / s.patch_ratio:.0f} mm body patch" if s.patch_ratio > 1 else ""
    print(f"grid {args.grid} (h = {s.h * 1000:.0f} mm{patch})")
    # chains of (key, polar, RPM, V, settings, label); a chain warm-starts along itself
    chains = [[(("hover", rpm), None, rpm, 0.0, s_hover, f"hover {rpm} RPM")]
              for rpm in (6000, 10000)]
    chains += [[(("bet", rpm, V), None, rpm, V, s, f"{rpm} RPM {V} m/s") for V in SPEEDS]
               for rpm in (6000, 8000)]
    if not args.core:
        chains += [[(("4412", V), "naca4412_re70k", 6000, V, s, f"NACA 4412 6000 RPM {V} m/s")]
                   for V in (6.1, 18.3)]
        chains += [[(("uniform", V), None, 6000, V, su, f"uniform 5.39 N {V} m/s")]
                   for V in SPEEDS]
    threads = DEFAULT_THREADS if args.workers == 1 else 1
    with ProcessPoolExecutor(max_workers=args.workers) as ex:
        rows = dict(kv for out in ex.map(run_chain, chains, [threads] * len(chains))
                    for kv in out)
    wall = time.perf_counter() - t_all

    h6, h10 = rows[("hover", 6000)], rows[("hover", 10000)]
    lines = [
        "# Coupled BET / momentum-source model vs the thesis",
        "",
        f"Produced by `python scripts/validate_coupled.py --grid {args.grid}"
        f"{' --tunnel' if args.tunnel else ''}{'' if args.wall_ghosts else ' --no-wall-ghosts'}"
        f"{f' --patch-ratio {s.patch_ratio}' if s.patch_ratio > 1 else ''}"
        f"{f' --window {s.window}' if s.window != 20 else ''} --max-updates {s.max_updates}"
        f"{' --core' if args.core else ''}` "
        f"(h = {s.h * 1000:.0f} mm{patch}, {wall / 60:.1f} min on this machine, "
        f"{args.workers} process{'es' if args.workers > 1 else ''}). D1A vehicle file, "
        "polar `d1a_blended`, AoA 0, no tip loss (as the thesis's coupled runs). Edgewise "
        "cases: " + ("between the slip walls of the Hammond test section, 60.9 x 91.4 cm "
                     "(the experiment's and the thesis's CFD domain); hover in free air."
                     if args.tunnel else "free air (open box)."),
        "",
        "## Hover",
        "",
        "| case | ours | experiment | error | thesis coupled |",
        "|---|---|---|---|---|",
        f"| lift 6000 RPM [N] | {h6.lift:.2f} | {EXP_HOVER[6000]:g} | "
        f"{h6.lift / EXP_HOVER[6000] - 1:+.1%} | {THESIS_COUPLED_6000:g} "
        f"({THESIS_COUPLED_6000 / EXP_HOVER[6000] - 1:+.1%}) |",
        f"| lift 10,000 RPM [N] | {h10.lift:.2f} | {EXP_HOVER[10000]:g} | "
        f"{h10.lift / EXP_HOVER[10000] - 1:+.1%} | - |",
        f"| rotor thrust per fan 6000 RPM [N] | {h6.thrust.mean():.2f} | 4.47-5.5 (est.) | - "
        "| - |",
        f"| duct + body share of lift 6000 RPM | {h6.duct_share:.1%} | 20-35 % (est.) | - | "
        "~25 % |",
        "",
        "## Edgewise flight, 0 deg AoA",
        "",
        "| RPM | V [m/s] | lift [N] | drag [N] | thrust front/aft [N] | M_y [N m] | share | "
        "converged |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for rpm in (6000, 8000):
        for V in SPEEDS:
            r = rows[("bet", rpm, V)]
            lines.append(f"| {rpm} | {V} | {r.lift:.2f} | {r.drag:.2f} | {r.thrust[0]:.2f} / "
                         f"{r.thrust[1]:.2f} | {r.pitch_moment:+.3f} | {r.duct_share:+.1%} | "
                         f"{r.converged} |")
    L6 = [rows[("bet", 6000, V)].lift for V in SPEEDS]
    D6 = [rows[("bet", 6000, V)].drag for V in SPEEDS]
    D8 = [rows[("bet", 8000, V)].drag for V in SPEEDS]
    T6 = [rows[("bet", 6000, V)].thrust.sum() for V in SPEEDS]
    aft = [bool(rows[("bet", 6000, V)].thrust[1] > rows[("bet", 6000, V)].thrust[0])
           for V in (10.7, 18.3)]
    polar_rows = ("4412", 6.1) in rows

    def yn(x):
        return "yes" if x else "NO"

    lines += [
        "",
        "## Trends the thesis reports (6000 RPM unless stated)",
        "",
        "| trend | thesis | ours | holds |",
        "|---|---|---|---|",
        f"| lift rises with speed | yes (exp. and coupled) | {L6[0]:.2f} -> {L6[1]:.2f} -> "
        f"{L6[2]:.2f} N | {yn(L6[0] < L6[1] < L6[2] and L6[0] > h6.lift)} |",
        f"| total fan thrust stays near hover | yes | {h6.thrust.sum():.2f} -> "
        + " -> ".join(f"{t:.2f}" for t in T6) + " N | "
        f"{yn(all(abs(t / h6.thrust.sum() - 1) < 0.15 for t in T6))} |",
        "| aft fan out-thrusts front at 10.7, 18.3 m/s | yes (coupled) | "
        + ", ".join("aft" if a else "front" for a in aft) + f" | {yn(all(aft))} |",
        "| drag rises with speed | nearly linear | " + " -> ".join(f"{d:.2f}" for d in D6)
        + f" N | {yn(D6[0] < D6[1] < D6[2])} |",
        "| drag grows with RPM (8000 vs 6000) | yes, more at high speed | "
        + ", ".join(f"{a:.2f} vs {b:.2f}" for a, b in zip(D8, D6, strict=True))
        + f" N | {yn(all(a > b for a, b in zip(D8, D6, strict=True)))} |",
    ] + (polar_trends(rows, L6, yn) if polar_rows else [
        "| NACA 4412 lift vs GOE 527 blend | +28 % (6.1), +45 % (18.3) | not run (--core) | - |",
        "| uniform 5.39 N disk: lift levels off or falls at top speed | yes | not run (--core) "
        "| - |"]) + [
        "",
        "Thesis coupled errors vs experiment at 6000 RPM: lift -4.2 % (hover), 9 % (10.7 m/s), "
        "~30 % low (18.3 m/s); drag 17 % (10.7) and 23 % (18.3). The wind-tunnel lift and drag "
        "curves (Fig. 3-11) are not in the surviving text, so the edgewise comparison is by "
        "trend.",
    ]
    fans = [f.name for f in v.fans]
    lines += [
        "",
        "## Blade flow, 6000 RPM (thesis ch. 5.3)",
        "",
        "Thesis: the blade AoA is highest on the advancing side, up to ~30 deg at 6.1 and 10.7 "
        "m/s and ~45 deg at 18.3 m/s, and lowest, to about -15 deg, on the retreating side "
        "near the hub; reversed outflow at the front of the front duct. Ours: advancing half "
        "psi 0-180 deg, retreating half inside r < R/2, reversed = upward axial inflow on the "
        "BET sampling disk.",
        "",
        "| V [m/s] | fan | max AoA advancing [deg] | min AoA retreating, r < R/2 [deg] | "
        "reversed inflow |",
        "|---|---|---|---|---|",
    ]
    for V in SPEEDS:
        for name, b in zip(fans, blade_flow(rows[("bet", 6000, V)], v), strict=True):
            lines.append(f"| {V} | {name} | {b['alpha_adv_max_deg']:.1f} | "
                         f"{b['alpha_ret_hub_min_deg']:.1f} | {b['reversed_share']:.0%} |")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(out)
    summary = {"|".join(map(str, k)): r.summary() | {"blade_flow": blade_flow(r, v)}
               for k, r in rows.items()}
    jtmp = out.with_suffix(".json.tmp")
    jtmp.write_text(json.dumps(summary, indent=1, default=float))
    jtmp.replace(out.with_suffix(".json"))
    print(f"wrote {out} ({wall / 60:.1f} min)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
