"""``ductuav export jsbsim``: the aero table and the vehicle file as a JSBSim aircraft.

The aircraft is the flight model of :mod:`ductuav.dynamics.vehicle_model` written as JSBSim XML,
so that JSBSim (FlightGear, SITL bridges, batch scripts) can fly it and a second, independent
implementation of the equations of motion checks ours (``tests/test_jsbsim.py``)::

    DIR/aircraft/<name>/<name>.xml          metrics, mass, planet, FCS, includes
    DIR/aircraft/<name>/aero_tables.xml     <aerodynamics>: the table's channels and the chain
                                            of functions from JSBSim properties to loads [SI]
    DIR/aircraft/<name>/reactions.xml       <external_reactions>: per-unit forces at the fan hubs
                                            and the reference point, pure moments
    DIR/aircraft/<name>/README.md           how it was made, what is approximated, properties
    DIR/ductuav_jsbsim.json                 provenance (table and vehicle hashes, options)

Units. JSBSim works in English units; the functions here take JSBSim's properties, convert them
to SI once (:data:`FT`, :data:`SLUG_FT3`), compute every load in SI exactly as the flight model
does, and convert the result to lbf / lbf ft once (:data:`LBF`, :data:`LBF_FT`). Locations are
written in inches, mass in lbs and inertia in slug ft^2 converted here with exact factors
(JSBSim's own KG*M2 factor, 1.35594, is 1e-4 off). Structural frame (JSBSim): x aft, y right,
z up, origin at the vehicle reference point: x_s = -x_b, y_s = y_b, z_s = -z_b.

What is exact and what is not is listed in the generated README (:func:`approximations`). The
table's cubic B-spline is exported exactly, as functions in a truncated-power basis
(:func:`spline_basis`; JSBSim's own <table> is linear only); so are the load chain, the hover
first-order term, the per-unit evaluation at the hub velocities, fan tilt, vanes, ram drag and
the rotor angular momentum. Approximated: the smooth saturations (hard clips in JSBSim), the
motor lag's discretisation, JSBSim's integrators, its atmosphere's density.
"""

from __future__ import annotations

import json
import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError

# --- exact unit factors (SI per English unit) ---------------------------------------------------
FT = 0.3048                      # m per ft
INCH = 0.0254                    # m per in
LBM = 0.45359237                 # kg per lbm
G_STD = 9.80665                  # m/s^2, standard gravity
LBF = LBM * G_STD                # N per lbf = 4.4482216152605
LBF_FT = LBF * FT                # N m per lbf ft
SLUG = LBF / FT                  # kg per slug = 14.593902937...
SLUG_FT3 = SLUG / FT ** 3        # kg/m^3 per slug/ft^3
SLUG_FT2 = SLUG * FT ** 2        # kg m^2 per slug ft^2
#: JSBSim's own lbs -> slug factor (FGJSBBase::slugtolb); emptywt is written so that JSBSim's
#: mass in slugs is exactly ours
JSBSIM_SLUGTOLB = 32.174049
#: WGS84 semi-major axis [ft] (JSBSim's default), radius of the spherical, non-rotating planet
PLANET_RADIUS_FT = 20925646.32546

NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_-]{0,63}$")
P = "ductuav/"                   # property prefix of everything this export defines


@dataclass(frozen=True)
class ExportOptions:
    """name: aircraft name (folder and file names); power: also export the fans' shaft power
    channels (outputs only, ~1/12 of the evaluation cost each)."""

    name: str = "d1a"
    power: bool = True

    def __post_init__(self):
        if not NAME_RE.match(self.name):
            raise ConfigError(f"export jsbsim: name {self.name!r} must match {NAME_RE.pattern}")


# --- a tiny expression language for <function> bodies --------------------------------------------
def prop(name: str):
    return ("property", name)


def val(x: float):
    return ("value", float(x))


def op(name: str, *args):
    return (name, *args)


def add(*a):
    return op("sum", *a)


def mul(*a):
    return op("product", *a)


def sub(a, b):
    return op("difference", a, b)


def div(a, b):
    return op("quotient", a, b)


def _emit(expr, parent: ET.Element) -> None:
    kind = expr[0]
    if kind == "property":
        ET.SubElement(parent, "property").text = expr[1]
    elif kind == "value":
        ET.SubElement(parent, "value").text = repr(expr[1])
    else:
        e = ET.SubElement(parent, kind)
        for a in expr[1:]:
            _emit(a, e)


def function(parent: ET.Element, name: str, expr, description: str = "") -> str:
    """Append ``<function name=...>`` computing ``expr``; returns the property name."""
    f = ET.SubElement(parent, "function", name=name)
    if description:
        ET.SubElement(f, "description").text = description
    _emit(expr, f)
    return name


def _fmt(x: float) -> str:
    return f"{x:.10g}"


# --- the table's B-spline, exactly -------------------------------------------------------------
def spline_basis(nodes: np.ndarray, x) -> np.ndarray:
    """Truncated-power basis of the table's interpolation space along one axis, at x (...,):
    s = (x - x_0) / (x_n - x_0), {1, s, .., s^d, (s - t_j)_+^3}, d = min(3, n - 1), knots t_j
    the scaled nodes x_2 .. x_{n-3} (cubic not-a-knot). Shape (..., n). The casadi B-spline of
    :mod:`ductuav.tables.interp` (degree min(3, n - 1), not-a-knot) is the interpolant of the
    grid values in exactly this space, so the tensor product of these bases with the
    coefficients of :func:`spline_coefficients` reproduces it to round-off."""
    nodes = np.asarray(nodes, float)
    lo, hi = nodes[0], nodes[-1]
    s = (np.asarray(x, float) - lo) / (hi - lo) if nodes.size > 1 else np.zeros_like(x)
    deg = min(3, nodes.size - 1)
    cols = [s ** m for m in range(deg + 1)]
    cols += [np.maximum(0.0, s - t) ** 3 for t in _knots(nodes)]
    return np.stack(cols, axis=-1)


def _knots(nodes: np.ndarray) -> np.ndarray:
    lo, hi = nodes[0], nodes[-1]
    return (nodes[2:-2] - lo) / (hi - lo) if nodes.size > 4 else np.zeros(0)


def spline_coefficients(table) -> np.ndarray:
    """D (nmu, nalpha, nk, nch): c(mu, alpha, k) = sum D_abc phi_a(mu) psi_b(alpha) chi_c(k)
    with the bases of :func:`spline_basis` (inputs clamped to the box first)."""
    inv = [np.linalg.inv(spline_basis(a, a)) for a in (table.mu, table.alpha, table.k)]
    return np.einsum("ia,jb,kc,abcn->ijkn", *inv, table.data)


def hover_coefficients(table) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) (nk, nch): a(k) = sum_c A_c chi_c(k), b(k) and the hover value c0(k)
    likewise: the k-interpolant of the hover slopes and value that
    :class:`~ductuav.tables.interp.AeroTable` uses (the same B-spline), in the k basis."""
    a, b, _ = table.hover_slopes
    inv = np.linalg.inv(spline_basis(table.k, table.k))
    return inv @ a, inv @ b, inv @ table.hover_values


def spline_error(table, n: int = 2000, seed: int = 0) -> float:
    """Max |exported spline - AeroTable| at n random points of the box, relative to each
    channel's largest grid value (round-off: ~1e-9; the README reports it)."""
    rng = np.random.default_rng(seed)
    pts = [rng.uniform(a[0], a[-1], n) for a in (table.mu, table.alpha, table.k)]
    D = spline_coefficients(table)
    ours = np.einsum("pa,pb,pc,abcn->pn", *(spline_basis(a, x) for a, x in
                                           zip((table.mu, table.alpha, table.k), pts,
                                               strict=True)), D)
    ref = np.maximum(np.abs(table.data).max(axis=(0, 1, 2)), 1e-30)
    return float(np.max(np.abs(ours - table.coefficient_array(*pts)) / ref))


def _basis_functions(fn, nodes: np.ndarray, x_prop: str, base: str) -> list[str]:
    """JSBSim functions of the basis of :func:`spline_basis` at the clamped property x;
    returns their property names (without the prefix)."""
    lo, hi = float(nodes[0]), float(nodes[-1])
    fn(base + "s", div(sub(op("min", val(hi), op("max", val(lo), pp(x_prop))), val(lo)),
                       val(hi - lo)),
       f"(clamp({x_prop}, {lo:.6g}, {hi:.6g}) - lo) / (hi - lo)")
    s = pp(base + "s")
    deg = min(3, nodes.size - 1)
    names = []
    for m in range(deg + 1):
        expr = val(1.0) if m == 0 else (s if m == 1 else mul(*([s] * m)))
        names.append(fn(base + f"b{len(names)}", expr)[len(P):])
    for t in _knots(nodes):
        names.append(fn(base + f"b{len(names)}",
                        op("pow", op("max", val(0.0), sub(s, val(float(t)))), val(3.0)),
                        f"(s - {t:.6g})_+^3")[len(P):])
    return names


def _units(model) -> list[tuple[str, np.ndarray, tuple[str, ...], bool]]:
    """(unit, point [m, body], owners, tilts) per evaluation point of the flight model."""
    hubs = model.hubs
    return [("front", hubs[0], ("front", "front_duct"), True),
            ("aft", hubs[1], ("aft", "aft_duct"), True),
            ("body", np.zeros(3), ("body",), False)]


class _Functions:
    """Appends named ``<function>`` elements (prefix :data:`P`) to one parent element."""

    def __init__(self, parent: ET.Element):
        self.parent = parent

    def __call__(self, name: str, expr, description: str = "") -> str:
        return function(self.parent, P + name, expr, description)


def pp(name: str):
    """The property of one of this export's functions."""
    return prop(P + name)


def _aerodynamics(model, opt: ExportOptions) -> ET.Element:
    """``<aerodynamics>``: SI state from JSBSim properties, the per-unit table lookups and the
    dimensional loads (every function is one formula of :class:`FlightModel`)."""
    tab = model.table
    aero = ET.Element("aerodynamics")
    fn = _Functions(aero)
    _state(fn, model)
    chi = _basis_functions(fn, tab.k, "k", "basis/k/")
    spline = (spline_coefficients(tab), hover_coefficients(tab))
    for unit, point, owners, tilts in _units(model):
        rr = np.asarray(point, float) - model.cg
        _unit_inflow(fn, unit, rr, tilts)
        _unit_channels(fn, tab, unit, owners, chi, spline, opt)
        if unit != "body":
            _unit_loads(fn, unit, np.asarray(point, float), model, model.effectors)
    _gyro(fn, model)
    for axis in ("X", "Y", "Z", "ROLL", "PITCH", "YAW"):   # empty: the loads are reactions
        ET.SubElement(aero, "axis", name=axis)
    return aero


def _state(fn, model) -> None:
    """SI velocities, density, fan speeds, k, the load scales and the tilt's cos and sin."""
    R = float(model.table.radius)
    for c in "uvw":
        fn(f"{c}-mps", mul(prop(f"velocities/{c}-aero-fps"), val(FT)),
           f"air-relative velocity {c}, body axes, at the CG [m/s]")
    fn("rho-kgm3", mul(prop("atmosphere/rho-slugs_ft3"), val(SLUG_FT3)), "density [kg/m^3]")
    for f in ("front", "aft"):
        fn(f"omega-{f}-rad_sec", mul(prop(f"fcs/{f}-rpm"), val(math.pi / 30.0)),
           f"{f} fan speed [rad/s]")
    fn("vt-mps", mul(pp("omega-front-rad_sec"), val(R)), "front tip speed Omega_f R [m/s]")
    fn("k", div(pp("omega-aft-rad_sec"), pp("omega-front-rad_sec")), "k = Omega_a / Omega_f")
    fn("qF-N", mul(pp("rho-kgm3"), val(math.pi * R * R), pp("vt-mps"), pp("vt-mps")),
       "force scale rho A (Omega_f R)^2 [N]")
    fn("qM-Nm", mul(pp("qF-N"), val(R)), "moment scale [N m]")
    fn("qP-W", mul(pp("qF-N"), pp("vt-mps")), "power scale [W]")
    fn("cos-tilt", op("cos", prop("fcs/tilt-rad")))
    fn("sin-tilt", op("sin", prop("fcs/tilt-rad")))


def _unit_inflow(fn, unit: str, rr: np.ndarray, tilts: bool) -> None:
    """Local air velocity v + w x (r - r_cg), hub axes v_h = C_bh^T v_air, then
    :func:`~ductuav.tables.interp.speed_aoa` (the lookup angle of
    :func:`~ductuav.tables.interp.table_aoa`), mu, the hover term's inputs and the rearward
    turn's sign."""
    from ..tables.interp import HOVER_BLEND_MU, REARWARD_BAND_DEG
    eps = 1e-3                               # speed_aoa's default regularisation [m/s]
    p_, q_, r_ = (prop(f"velocities/{c}-rad_sec") for c in "pqr")
    b = f"{unit}/"
    ua = fn(b + "ua-mps", add(pp("u-mps"), mul(q_, val(rr[2])), mul(val(-rr[1]), r_)))
    va = fn(b + "va-mps", add(pp("v-mps"), mul(r_, val(rr[0])), mul(val(-rr[2]), p_)))
    wa = fn(b + "wa-mps", add(pp("w-mps"), mul(p_, val(rr[1])), mul(val(-rr[0]), q_)))
    if tilts:
        ct, st = pp("cos-tilt"), pp("sin-tilt")
        fn(b + "uh-mps", add(mul(ct, prop(ua)), mul(st, prop(wa))),
           "hub-axes velocity u_h = cos(tau) u + sin(tau) w")
        fn(b + "wh-mps", sub(mul(ct, prop(wa)), mul(st, prop(ua))),
           "w_h = cos(tau) w - sin(tau) u")
        fn(b + "vh-mps", prop(va))
    else:
        fn(b + "uh-mps", prop(ua))
        fn(b + "wh-mps", prop(wa))
    uh, wh = pp(b + "uh-mps"), pp(b + "wh-mps")
    fn(b + "s-mps", op("sqrt", add(mul(uh, uh), mul(wh, wh), val(eps * eps))),
       "s = sqrt(u^2 + w^2 + eps^2) (speed_aoa)")
    fn(b + "V-mps", sub(pp(b + "s-mps"), val(eps)), "V = s - eps")
    fn(b + "alpha-rad", mul(val(2.0), op("atan2", wh, add(op("abs", uh), pp(b + "s-mps")))),
       "table lookup angle 2 atan2(w, |u| + s) (table_aoa: the mirrored direction in "
       "rearward flight)")
    fn(b + "mu", div(pp(b + "V-mps"), pp("vt-mps")), "mu = V / (Omega_f R)")
    mu = pp(b + "mu")
    fn(b + "mux", div(uh, pp("vt-mps")), "mu_x = u_h / (Omega_f R)")
    fn(b + "muz", div(wh, pp("vt-mps")), "mu_z = w_h / (Omega_f R)")
    fn(b + "absmux", op("abs", pp(b + "mux")))
    fn(b + "dmux", sub(pp(b + "mux"), mul(mu, op("cos", pp(b + "alpha-rad")))),
       "mu_x - mu cos(alpha) (hover first-order term)")
    fn(b + "dmuz", sub(pp(b + "muz"), mul(mu, op("sin", pp(b + "alpha-rad")))),
       "mu_z - mu sin(alpha)")
    x = div(mu, val(HOVER_BLEND_MU))
    fn(b + "beta", op("pow", op("max", val(0.0), sub(val(1.0), mul(x, x))), val(3.0)),
       "hover blend (1 - (mu / mu_b)^2)^3, 0 beyond mu_b")
    band = math.sin(math.radians(REARWARD_BAND_DEG))
    r = op("min", val(1.0), op("max", val(-1.0), div(pp(b + "mux"), add(
        val(HOVER_BLEND_MU), mul(val(band), mu)))))
    fn(b + "r", r, "mu_x / (mu_b + mu sin(band)), clamped to [-1, 1]")
    rp = pp(b + "r")
    fn(b + "sign", mul(val(1.0 / 8.0), rp, add(val(15.0), mul(val(-10.0), rp, rp),
                                               mul(val(3.0), rp, rp, rp, rp))),
       "smooth_sign(r) = r (15 - 10 r^2 + 3 r^4) / 8 (the rearward turn)")


def _k_sum(coef: np.ndarray, chi) -> tuple:
    return add(*(mul(val(coef[c]), pp(n)) for c, n in enumerate(chi)))


def _unit_channels(fn, tab, unit: str, owners, chi, spline, opt: ExportOptions) -> None:
    """The unit's table channels: sum D_abc phi_a(mu) psi_b(alpha) chi_c(k) + the hover term
    beta (a(k) dmu_x + b(k) dmu_z), the rearward turn of the odd loads P delta (the formulas
    of :meth:`AeroTable._loads_function`), then dimensional: coefficient x scale."""
    D, (HA, HB, HC) = spline
    b = f"{unit}/"
    phi = _basis_functions(fn, tab.mu, b + "mu", f"basis/{b}mu/")
    psi = _basis_functions(fn, tab.alpha, b + "alpha-rad", f"basis/{b}alpha/")
    T = {(ia, ib, ic): fn(f"basis/{b}T{ia}_{ib}_{ic}", mul(pp(na), pp(nb), pp(nc)))
         for ia, na in enumerate(phi) for ib, nb in enumerate(psi) for ic, nc in enumerate(chi)}
    sel = tuple(j for j, ch in enumerate(tab.channels)
                if _quantity(ch, owners) not in (None, *(() if opt.power else ("power",))))
    P = tab.odd_projection(sel)
    for j in sel:
        ch = tab.channels[j]
        expr = add(*(mul(val(D[i + (j,)]), prop(t)) for i, t in T.items()))
        a, bb = _k_sum(HA[:, j], chi), _k_sum(HB[:, j], chi)
        expr = add(expr, mul(pp(b + "beta"), add(mul(a, pp(b + "dmux")),
                                                 mul(bb, pp(b + "dmuz")))))
        fn(f"coef-table/{ch}", expr, f"table channel {ch}: the table's B-spline in the "
           "truncated-power basis, + the hover first-order term")
        if not P[:, sel.index(j)].any():
            continue
        mx, amx = pp(b + "mux"), pp(b + "absmux")
        g = sub(pp(f"coef-table/{ch}"), add(
            mul(pp(b + "beta"), a, sub(mx, amx)), _k_sum(HC[:, j], chi), mul(a, amx),
            mul(bb, pp(b + "muz"))))
        fn(f"delta/{ch}", add(mul(sub(pp(b + "sign"), val(1.0)), g),
                              mul(sub(val(1.0), pp(b + "beta")), a, sub(mx, amx))),
           "(s - 1) G + (1 - beta) a (mu_x - |mu_x|): the rearward turn (tables.interp)")
    for i, j in enumerate(sel):
        ch = tab.channels[j]
        turn = [mul(val(P[i, m]), pp(f"delta/{tab.channels[sel[m]]}"))
                for m in np.flatnonzero(P[i])]
        expr = add(pp(f"coef-table/{ch}"), *turn) if turn else pp(f"coef-table/{ch}")
        fn(f"coef/{ch}", expr, f"table channel {ch}, with the rearward turn of its odd part")
        kind = _kind(ch)
        scale = {"force": "qF-N", "moment": "qM-Nm", "power": "qP-W"}[kind]
        unit_s = {"force": "N", "moment": "Nm", "power": "W"}[kind]
        fn(f"{ch}-{unit_s}", mul(pp(f"coef/{ch}"), pp(scale)))


def _quantity(ch: str, owners) -> str | None:
    return next((ch[len(o) + 1:] for o in owners if ch.startswith(o + "_")
                 and ch[len(o) + 1:] in _QUANT), None)


_QUANT = ("Fx", "Fy", "Fz", "Mx", "My", "Mz", "power")


def _kind(ch: str) -> str:
    from ..tables.store import channel_kind
    return channel_kind(ch)


def _unit_loads(fn, unit, r, model, ef):
    """One ducted-fan unit: rotor + duct in hub axes, ram drag, vanes, turned to body axes."""
    b = f"{unit}/"
    fz = pp(f"{unit}_Fz-N")
    fn(b + "thrust-N", mul(val(0.5), add(mul(val(-1.0), fz), op("sqrt", add(
        mul(fz, fz), val(1e-4))))), "T = smooth_pos(-Fz_rotor, 0.01 N)")
    fn(b + "mdot-kgs", op("sqrt", mul(pp("rho-kgm3"), val(model.area * 0.5),
                                      pp(b + "thrust-N"))), "mdot = sqrt(rho A T / 2)")
    fn(b + "vane-rad", prop(f"fcs/{unit}-vane-rad"))
    d = pp(b + "vane-rad")
    T = pp(b + "thrust-N")
    F = {c: add(pp(f"{unit}_F{c}-N"), pp(f"{unit}_duct_F{c}-N")) for c in "xyz"}
    F["y"] = add(F["y"], mul(val(-1.0), pp(b + "mdot-kgs"), pp(b + "vh-mps")))
    Md = {c: pp(f"{unit}_duct_M{c}-Nm") for c in "xyz"}
    Fd = {c: pp(f"{unit}_duct_F{c}-N") for c in "xyz"}
    # duct moment about the reference point -> about the hub: Md - r x Fd
    M = {"x": add(pp(f"{unit}_Mx-Nm"), Md["x"], mul(val(-r[1]), Fd["z"]), mul(val(r[2]), Fd["y"])),
         "y": add(pp(f"{unit}_My-Nm"), Md["y"], mul(val(-r[2]), Fd["x"]), mul(val(r[0]), Fd["z"])),
         "z": add(pp(f"{unit}_Mz-Nm"), Md["z"], mul(val(-r[0]), Fd["y"]), mul(val(r[1]), Fd["x"]))}
    Fv = {"x": val(0.0), "y": mul(val(ef.vane_eta), T, op("sin", d)),
          "z": mul(val(ef.vane_eta), T, sub(val(1.0), op("cos", d)))}
    ct, st = pp("cos-tilt"), pp("sin-tilt")

    def turn(v):   # C_bh v, C_bh = R_y(-tau)
        return {"x": sub(mul(ct, v["x"]), mul(st, v["z"])), "y": v["y"],
                "z": add(mul(st, v["x"]), mul(ct, v["z"]))}

    for c, e in turn(F).items():
        fn(b + f"F{c}-body-N", e)
    for c, e in turn(Fv).items():
        fn(b + f"F{c}-vane-N", e)
    for c, e in turn(M).items():
        fn(b + f"M{c}-hub-Nm", e)
    # vane force acts at the duct exit, r + C_bh (0, 0, exit_depth): its moment about the hub
    h = model.exit_depth
    ex, ez = mul(val(-h), st), mul(val(h), ct)
    fvx, fvy, fvz = (pp(b + f"F{c}-vane-N") for c in "xyz")
    fn(b + "Mx-vane-Nm", mul(val(-1.0), ez, fvy))
    fn(b + "My-vane-Nm", sub(mul(ez, fvx), mul(ex, fvz)))
    fn(b + "Mz-vane-Nm", mul(ex, fvy))


def _gyro(fn, model):
    """Rotor angular momentum h_r = z_h J_r sum s_i Omega_i and M = -(w x h_r) - dh_r/dt with
    dOmega_i/dt = (Omega_c,i - Omega_i) / tau_m (the motor lag)."""
    J = model.J_r
    s_f, s_a = (float(s) for s in model.spins)
    fn("rotor/h-Nms", mul(val(J), add(mul(val(s_f), pp("omega-front-rad_sec")),
                                      mul(val(s_a), pp("omega-aft-rad_sec")))),
       "J_r (s_f Omega_f + s_a Omega_a) [N m s], along z_h")
    rate = {f: mul(val(math.pi / 30.0 / model.tau_m),
                   sub(prop(f"fcs/{f}-rpm-cmd-clipped"), prop(f"fcs/{f}-rpm")))
            for f in ("front", "aft")}
    fn("rotor/hdot-Nm", mul(val(J), add(mul(val(s_f), rate["front"]), mul(val(s_a), rate["aft"]))),
       "J_r (s_f dOmega_f/dt + s_a dOmega_a/dt) [N m], along z_h")
    ct, st = pp("cos-tilt"), pp("sin-tilt")
    h, hd = pp("rotor/h-Nms"), pp("rotor/hdot-Nm")
    hx, hz = mul(val(-1.0), st, h), mul(ct, h)         # z_h = (-sin tau, 0, cos tau)
    hdx, hdz = mul(val(-1.0), st, hd), mul(ct, hd)
    p_, q_, r_ = (prop(f"velocities/{c}-rad_sec") for c in "pqr")
    # -(w x h) - hdot, h_y = 0
    fn("rotor/Mx-Nm", sub(mul(val(-1.0), mul(q_, hz)), hdx))
    fn("rotor/My-Nm", sub(sub(mul(p_, hz), mul(r_, hx)), val(0.0)))
    fn("rotor/Mz-Nm", sub(mul(q_, hx), hdz))


def _external_reactions(model) -> ET.Element:
    """Forces at the fan hubs and the reference point, pure moments; N -> lbf, N m -> lbf ft."""
    er = ET.Element("external_reactions")
    locs = {"front": model.hubs[0], "aft": model.hubs[1], "body": np.zeros(3)}
    dirs = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}

    def force(name, loc, c, terms):
        f = ET.SubElement(er, "force", name=name, frame="BODY")
        e = ET.SubElement(f, "function")
        _emit(mul(add(*(prop(P + t) for t in terms), val(0.0)), val(1.0 / LBF)), e)
        lo = ET.SubElement(f, "location", unit="IN")
        for a, x in zip("xyz", structural_in(loc), strict=True):
            ET.SubElement(lo, a).text = _fmt(x)
        di = ET.SubElement(f, "direction")
        for a, x in zip("xyz", dirs[c], strict=True):
            ET.SubElement(di, a).text = str(x)

    def moment(name, c, terms):
        m = ET.SubElement(er, "moment", name=name, frame="BODY")
        e = ET.SubElement(m, "function")
        _emit(mul(add(*(prop(P + t) for t in terms), val(0.0)), val(1.0 / LBF_FT)), e)
        di = ET.SubElement(m, "direction")
        for a, x in zip("xyz", dirs[c], strict=True):
            ET.SubElement(di, a).text = str(x)

    for c in "xyz":
        for u in ("front", "aft"):
            force(f"{u}-F{c}", locs[u], c, [f"{u}/F{c}-body-N", f"{u}/F{c}-vane-N"])
        force(f"body-F{c}", locs["body"], c, [f"body_F{c}-N"])
    for c in "xyz":
        for u in ("front", "aft"):
            moment(f"{u}-M{c}", c, [f"{u}/M{c}-hub-Nm", f"{u}/M{c}-vane-Nm"])
        moment(f"body-M{c}", c, [f"body_M{c}-Nm"])
        moment(f"rotor-M{c}", c, [f"rotor/M{c}-Nm"])
    return er


def structural_in(r_b) -> tuple[float, float, float]:
    """Body point [m] -> JSBSim structural frame [in] (x aft, y right, z up)."""
    x, y, z = (float(v) for v in r_b)
    return (-x / INCH, y / INCH, -z / INCH)


def _flight_control(model) -> ET.Element:
    """Motor lags and effector limits, driven by fcs/* command properties."""
    fc = ET.Element("flight_control", name="ductuav")
    ch = ET.SubElement(fc, "channel", name="motors")
    m = model.vehicle.motor
    for f in ("front", "aft"):
        g = ET.SubElement(ch, "pure_gain", name=f"fcs/{f}-rpm-cmd-clipped")
        ET.SubElement(g, "input").text = f"fcs/{f}-rpm-cmd"
        ET.SubElement(g, "gain").text = "1.0"
        cl = ET.SubElement(g, "clipto")
        ET.SubElement(cl, "min").text = _fmt(m.rpm_min)
        ET.SubElement(cl, "max").text = _fmt(m.rpm_max)
        a = ET.SubElement(ch, "actuator", name=f"fcs/{f}-rpm")
        ET.SubElement(a, "input").text = f"fcs/{f}-rpm-cmd-clipped"
        ET.SubElement(a, "lag").text = _fmt(1.0 / m.time_constant)
        ET.SubElement(a, "rate_limit").text = _fmt(m.slew_rpm_per_s)
    ch = ET.SubElement(fc, "channel", name="effectors")
    ef = model.effectors
    lim = math.degrees(ef.vane_limit)
    for f, sign in (("front", 1.0), ("aft", -1.0)):
        s = ET.SubElement(ch, "summer", name=f"fcs/{f}-vane-rad")
        ET.SubElement(s, "input").text = "fcs/vane-common-cmd-rad"
        ET.SubElement(s, "input").text = ("fcs/vane-diff-cmd-rad" if sign > 0
                                          else "-fcs/vane-diff-cmd-rad")
        cl = ET.SubElement(s, "clipto")
        ET.SubElement(cl, "min").text = _fmt(-math.radians(lim))
        ET.SubElement(cl, "max").text = _fmt(math.radians(lim))
    g = ET.SubElement(ch, "pure_gain", name="fcs/tilt-rad")
    ET.SubElement(g, "input").text = "fcs/tilt-cmd-rad"
    ET.SubElement(g, "gain").text = "1.0" if ef.tilt_limit > 0 else "0.0"
    cl = ET.SubElement(g, "clipto")
    ET.SubElement(cl, "min").text = _fmt(-ef.tilt_limit)
    ET.SubElement(cl, "max").text = _fmt(ef.tilt_limit)
    return fc


def _main_file(model, name: str) -> ET.Element:
    v = model.vehicle
    root = ET.Element("fdm_config", name=name, version="2.0", release="ALPHA")
    root.set("{http://www.w3.org/2001/XMLSchema-instance}noNamespaceSchemaLocation",
             "http://jsbsim.sourceforge.net/JSBSim.xsd")
    hd = ET.SubElement(root, "fileheader")
    ET.SubElement(hd, "author").text = "ductuav export jsbsim"
    ET.SubElement(hd, "description").text = (
        f"{v.name}: ductuav flight model (aero table {Path(model.table.source).name}) as a "
        "JSBSim aircraft; see README.md beside this file")
    # a spherical, non-rotating planet with g = 9.80665 m/s^2 at the surface: the flight
    # model's flat, non-rotating earth to within the gravity gradient (3e-6 m/s^2 per m)
    pl = ET.SubElement(root, "planet", name="ductuav flat-earth equivalent")
    for tag in ("semimajor_axis", "semiminor_axis"):
        ET.SubElement(pl, tag, unit="FT").text = repr(PLANET_RADIUS_FT)
    ET.SubElement(pl, "rotation_rate", unit="RAD/SEC").text = "0.0"
    ET.SubElement(pl, "GM", unit="FT3/SEC2").text = repr(
        model.g / FT * PLANET_RADIUS_FT ** 2)
    ET.SubElement(pl, "J2").text = "0.0"
    me = ET.SubElement(root, "metrics")
    R = v.rotor.radius
    ET.SubElement(me, "wingarea", unit="FT2").text = _fmt(2 * math.pi * R * R / FT ** 2)
    ET.SubElement(me, "wingspan", unit="FT").text = _fmt(v.body.width / FT)
    ET.SubElement(me, "chord", unit="FT").text = _fmt(v.body.length / FT)
    for tag in ("AERORP", "EYEPOINT", "VRP"):
        lo = ET.SubElement(me, "location", name=tag, unit="IN")
        for a in "xyz":
            ET.SubElement(lo, a).text = "0"
    mb = ET.SubElement(root, "mass_balance")
    I_ = np.asarray(model.inertia, float)
    if I_.ndim == 2:
        if np.any(np.abs(I_ - np.diag(np.diag(I_))) > 0):
            raise ConfigError(f"{v.source}: mass.inertia has products of inertia; the JSBSim "
                              "export writes principal moments only")
        I_ = np.diag(I_)
    for tag, x in zip(("ixx", "iyy", "izz"), I_, strict=True):
        ET.SubElement(mb, tag, unit="SLUG*FT2").text = repr(float(x) / SLUG_FT2)
    ET.SubElement(mb, "emptywt", unit="LBS").text = repr(model.mass / SLUG * JSBSIM_SLUGTOLB)
    lo = ET.SubElement(mb, "location", name="CG", unit="IN")
    for a, x in zip("xyz", structural_in(model.cg), strict=True):
        ET.SubElement(lo, a).text = repr(x)
    ET.SubElement(root, "ground_reactions")
    root.append(_flight_control(model))
    ET.SubElement(root, "aerodynamics", file="aero_tables.xml")
    ET.SubElement(root, "external_reactions", file="reactions.xml")
    return root


def approximations(err: float, rho: float) -> list[str]:
    """The README's list of what is not the flight model's formula."""
    return [
        "Table interpolation: exact. JSBSim <table> elements interpolate linearly, ductuav with "
        "a cubic not-a-knot B-spline, so the tables are written as functions instead: the same "
        "spline in the truncated-power basis over the table's own axes (mu, alpha, k; inputs "
        "clamped to the box as in ductuav), coefficients solved here; its largest difference "
        f"from ductuav's interpolant at 2000 random points is {err:.1e} of a channel's largest "
        "value (round-off). The per-fan aero torque channel is not exported (its Mz is).",
        "Saturations: the flight model's smooth saturations (softplus, within s exp(-d/s) of a "
        "hard clip d inside the limits; s = 20 RPM for the speed command, 1 % of the slew limit, "
        "0.2 deg for vanes and tilt) are JSBSim hard clips (clipto, rate_limit).",
        "Motors: dOmega/dt = sat((Omega_c - Omega)/tau, -S, S) is a JSBSim <actuator> with "
        "<lag> 1/tau (Tustin-discretised first-order lag; its coefficients are computed from "
        "the time step when the aircraft loads: set dt first) followed by <rate_limit> S; the "
        "rotor-angular-momentum reaction uses (Omega_c - Omega)/tau.",
        "Fan-speed guard: the flight model clips Omega to [0.5 rpm_min, 2 rpm_max] inside the "
        "loads; JSBSim's RPM never leaves [rpm_min, rpm_max] (clipped command, lag), so it is "
        "omitted.",
        "Earth: a spherical, non-rotating planet of WGS84 radius with g = 9.80665 m/s^2 at the "
        "surface (the flight model's flat, non-rotating earth; JSBSim's gravity falls by "
        "3.1e-6 m/s^2 per metre of altitude). Fly near sea level.",
        "Density: JSBSim's atmosphere (atmosphere/rho-slugs_ft3; 1.22501 kg/m^3 at sea level in "
        "its standard atmosphere, and falling with altitude) replaces the flight model's "
        f"constant table density ({rho:g} kg/m^3 here); `ductuav jsbsim` offsets the "
        "atmosphere's temperature (atmosphere/delta-T) so that they agree at the start.",
        "Integration: JSBSim's own schemes (set simulation/integrator/* properties; ductuav "
        "jsbsim sets Adams-Bashforth 3 for rates and positions) instead of RK4.",
        "Turbulence and the SAS of scenario files are not exported (JSBSim has its own "
        "atmosphere/turbulence and autopilot components).",
    ]


def _readme(model, opt: ExportOptions, err, record) -> str:
    lines = [f"# {opt.name}: {model.vehicle.name} as a JSBSim aircraft", "",
             "Written by `ductuav export jsbsim` from the aero table "
             f"`{record['table']}` (data sha256 {record['table_data_sha256'][:16]}...) and the "
             f"vehicle file `{record['vehicle']}` (sha256 {record['vehicle_sha256'][:16]}...); "
             f"ductuav {record['ductuav_version']}.", "",
             "## Fly it", "",
             "```python", "import jsbsim",
             "fdm = jsbsim.FGFDMExec(None)",
             "fdm.set_aircraft_path('<out>/aircraft'); fdm.set_engine_path('<out>/aircraft')",
             "fdm.set_systems_path('<out>/aircraft')",
             "fdm.set_dt(0.005)                     # before loading (the motor lags)",
             f"fdm.load_model('{opt.name}')",
             "fdm['fcs/front-rpm-cmd'] = RPM_FRONT  # e.g. from ductuav trim --json",
             "fdm['fcs/aft-rpm-cmd'] = RPM_AFT",
             "fdm.run_ic(); fdm.run()", "```", "",
             "or `ductuav jsbsim trim|run` (the trim of `ductuav trim`, the inputs of a "
             "scenario file).", "",
             "## Controls (fcs properties)", "",
             "| property | unit | limits |", "|---|---|---|",
             f"| fcs/front-rpm-cmd, fcs/aft-rpm-cmd | RPM | "
             f"[{model.vehicle.motor.rpm_min:g}, {model.vehicle.motor.rpm_max:g}], lag "
             f"{model.tau_m:g} s, slew {model.vehicle.motor.slew_rpm_per_s:g} RPM/s |",
             f"| fcs/vane-common-cmd-rad, fcs/vane-diff-cmd-rad | rad | per duct +/-"
             f"{model.effectors.vane_limit:.6g} (front c + d, aft c - d) |",
             f"| fcs/tilt-cmd-rad | rad | +/-{model.effectors.tilt_limit:.6g} |", "",
             "Outputs: `fcs/front-rpm`, `fcs/aft-rpm` (fan speeds), `ductuav/...` (every "
             "intermediate in SI, units in the names: `ductuav/front/thrust-N`, "
             "`ductuav/front_power-W`, ...).", "",
             "## Units and frames", "",
             "JSBSim properties are converted to SI once (ft = 0.3048 m, slug/ft^3 = "
             f"{SLUG_FT3:.10g} kg/m^3), loads computed in SI and converted to lbf "
             f"({LBF:.13g} N) and lbf ft ({LBF_FT:.13g} N m). Locations in inches in the "
             "structural frame (x aft, y right, z up; origin the vehicle reference point), "
             "mass in lbs with JSBSim's slug factor (mass in slugs exact), inertia in slug ft^2.",
             "", "## Approximations (everything else is the flight model's formula)", ""]
    lines += [f"- {a}" for a in approximations(err, model.rho)]
    lines += ["", "## Not modelled (as in ductuav)", "",
              "Sideslip in the table (ram drag only), ground contact (no gear; "
              "`ground_reactions` is empty), motor power limit (reported, not enforced).", ""]
    return "\n".join(lines)


def _xml_text(root: ET.Element) -> str:
    ET.indent(root, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def aircraft_files(model, opt: ExportOptions) -> tuple[dict[str, str], dict]:
    """{relative path: text} of the aircraft and its provenance record."""
    from .. import __version__
    err = spline_error(model.table)
    tab = model.table
    record = {"schema": "ductuav.jsbsim_export/1", "ductuav_version": __version__,
              "name": opt.name, "power": opt.power, "table": tab.source,
              "table_data_sha256": tab.attrs.get("data_sha256", ""),
              "vehicle": model.vehicle.source, "vehicle_sha256": model.vehicle.sha256,
              "accepted_table_mismatch": list(model.accepted_table_mismatch),
              "body_lateral": getattr(model, "body_lateral", "table"),
              "spline_error_rel": err}
    d = f"aircraft/{opt.name}/"
    files = {d + f"{opt.name}.xml": _xml_text(_main_file(model, opt.name)),
             d + "aero_tables.xml": _xml_text(_aerodynamics(model, opt)),
             d + "reactions.xml": _xml_text(_external_reactions(model)),
             d + "README.md": _readme(model, opt, err, record),
             "ductuav_jsbsim.json": json.dumps(record, indent=2) + "\n"}
    return files, record


def write_aircraft(model, out, opt: ExportOptions | None = None, *, force: bool = False) -> dict:
    """Write the JSBSim aircraft of a :class:`FlightModel` into ``out`` (a temporary sibling
    folder renamed at the end). Returns the provenance record."""
    from ..io import check_export_dir, write_export_folder
    opt = opt or ExportOptions()
    out = check_export_dir(out, force)
    files, record = aircraft_files(model, opt)
    write_export_folder(out, {rel: (lambda p, t=text: p.write_text(t))
                              for rel, text in files.items()}, "export jsbsim")
    return record
