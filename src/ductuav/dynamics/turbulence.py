"""Dryden turbulence, low-altitude forms of MIL-F-8785C (= MIL-HDBK-1797), seeded.

Altitude h in feet (clamped to 10 .. 1000 ft), W20 the wind speed at 20 ft (light 15 kt,
moderate 30 kt, severe 45 kt)::

    L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2                     [ft]
    sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4

Forming filters (airspeed V, time constants T = L / V), MIL-F-8785C::

    H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + T_u s)
    H_v(s) = sigma_v sqrt(L_v / (pi V)) (1 + sqrt(3) T_v s) / (1 + T_v s)^2
    H_w(s) = sigma_w sqrt(L_w / (pi V)) (1 + sqrt(3) T_w s) / (1 + T_w s)^2

(MIL-HDBK-1797 writes the v, w filters with 2 L_v, 2 L_w and L_v = L_u / 2, L_w = h / 2: the
same filters.) With the one-sided spectra of the standards, white noise of intensity pi drives
them: the discrete noise is N(0, pi / dt), held over each step (filters discretised exactly for
a held input; one random stream per axis, ``default_rng([seed, axis])``). The filters
start from their stationary distribution (a burn-in of 10 time constants), so the record is
stationary from t = 0. The gusts are taken along the body axes
(u_g along x_b, w_g along z_b, both + as wind along the axis: the air velocity in body axes);
rotational gust components are not modelled. Frozen turbulence is ill-defined in hover: V is
clamped to ``v_min`` (1 m/s by default), giving long correlation times there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from ..errors import ConfigError

FT = 0.3048
KT = 0.514444
W20_LEVELS = {"light": 15.0 * KT, "moderate": 30.0 * KT, "severe": 45.0 * KT}


@dataclass(frozen=True)
class DrydenTurbulence:
    """Dryden gusts. airspeed [m/s], altitude [m], w20 [m/s] (or :meth:`from_intensity`),
    seed: the numpy ``default_rng`` seed (same seed, same record)."""

    airspeed: float
    altitude: float
    w20: float
    seed: int = 0
    v_min: float = 1.0

    def __post_init__(self):
        for name in ("airspeed", "altitude", "w20"):
            v = getattr(self, name)
            if not np.isfinite(v) or v < 0:
                raise ConfigError(f"turbulence: {name} = {v} must be finite and >= 0")

    @classmethod
    def from_intensity(cls, intensity: str, airspeed: float, altitude: float, seed: int = 0):
        if intensity not in W20_LEVELS:
            raise ConfigError(f"turbulence intensity {intensity!r} is not one of "
                              f"{', '.join(W20_LEVELS)}")
        return cls(airspeed, altitude, W20_LEVELS[intensity], seed)

    @property
    def scales(self) -> tuple[np.ndarray, np.ndarray]:
        """(L_u, L_v, L_w) [m] and (sigma_u, sigma_v, sigma_w) [m/s]."""
        h = float(np.clip(self.altitude / FT, 10.0, 1000.0))
        a = 0.177 + 0.000823 * h
        L = np.array([h / a**1.2, h / a**1.2, h]) * FT
        sw = 0.1 * self.w20
        su = sw / a**0.4
        return L, np.array([su, su, sw])

    def filters(self) -> list[signal.lti]:
        """The continuous forming filters (u, v, w)."""
        V = max(self.airspeed, self.v_min)
        L, s = self.scales
        out = []
        for i in range(3):
            T = L[i] / V
            if i == 0:
                K = s[i] * np.sqrt(2 * L[i] / (np.pi * V))
                out.append(signal.lti([K], [T, 1.0]))
            else:
                K = s[i] * np.sqrt(L[i] / (np.pi * V))
                out.append(signal.lti([K * np.sqrt(3) * T, K], [T * T, 2 * T, 1.0]))
        return out

    def generate(self, n: int, dt: float) -> np.ndarray:
        """Gust velocities (n, 3) [m/s, body axes] at t = 0, dt, ..., (n - 1) dt."""
        if n < 1 or not dt > 0:
            raise ConfigError(f"turbulence: need n >= 1 and dt > 0 (got {n}, {dt})")
        V = max(self.airspeed, self.v_min)
        L, _ = self.scales
        burn = int(np.ceil(10 * L.max() / V / dt))
        out = np.zeros((n, 3))
        for i, flt in enumerate(self.filters()):
            # one stream per axis: a longer record extends a shorter one with the same seed
            noise_i = np.random.default_rng([self.seed, i]).standard_normal(burn + n)
            noise_i *= np.sqrt(np.pi / dt)
            ss = flt.to_ss()
            Ad, Bd, Cd, Dd, _ = signal.cont2discrete((ss.A, ss.B, ss.C, ss.D), dt, "zoh")
            num, den = signal.ss2tf(Ad, Bd, Cd, Dd)
            y = signal.lfilter(num[0], den, noise_i)
            out[:, i] = y[burn:]
        return out
