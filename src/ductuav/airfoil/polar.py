"""Airfoil polar: tabulated CL, CD extended to +/-180 deg and interpolated C1 and periodic.

Pipeline (built once per polar):

1. Table (alpha_deg, cl, cd), usually from a CSV file (format: :mod:`ductuav.airfoil.csvpolar`:
   ``# reynolds: 70000`` and ``# source: ...`` headers, column line ``alpha_deg,cl,cd[,cm]``,
   strictly increasing alpha within [-180, 180], cd > 0, at least 5 rows).
2. Inside the table range: shape-preserving PCHIP of the table (Fritsch & Carlson 1980).
   Outside: Viterna-Corrigan / AirfoilPrep extension to +/-180 deg with
   Cd_max = 1.11 + 0.018 AR (AR <= 50), see :mod:`ductuav.airfoil.viterna`. A table that
   already spans [-180, 180] is used as is.
3. The extended curve is sampled on a uniform grid of 0.1 deg over [-180, 180) and a periodic
   PCHIP is built on the samples: cubic Hermite cells whose node slopes are the harmonic mean
   of the neighbouring secants (zero at local extrema), so the result is C1, periodic with
   period 2 pi, and never overshoots the samples (CD stays > 0).
4. A lookup wraps alpha into [-pi, pi), computes the cell index and evaluates one cubic:
   y = c0 + s (c1 + s (c2 + s c3)), s in [0, 1) the position inside the cell.

Angles are in radians in every method; ``alpha_deg`` appears only in the table edge data.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

from ..errors import ConfigError
from .csvpolar import read_polar_csv
from .viterna import extend_polar, viterna_cd_max

GRID_STEP_DEG = 0.1
_N_GRID = int(round(360.0 / GRID_STEP_DEG))
_H = 2.0 * math.pi / _N_GRID  # cell width [rad]
_INV_H = 1.0 / _H
_OFFSET = math.pi * _INV_H


def periodic_pchip_slopes(y: np.ndarray) -> np.ndarray:
    """Node slopes (per cell width) of a periodic PCHIP through uniformly spaced ``y``.

    y[k] sampled at x_k = x_0 + k h, with y[N] == y[0]. Secants d_k = y[k+1] - y[k];
    slope m_k = 2 d_{k-1} d_k / (d_{k-1} + d_k) where d_{k-1} d_k > 0, else 0
    (Fritsch & Carlson 1980, equal-spacing harmonic mean). Works on the last axis.
    """
    d = np.roll(y, -1, axis=-1) - y  # d_k = y_{k+1} - y_k
    d_prev = np.roll(d, 1, axis=-1)
    prod = d * d_prev
    with np.errstate(divide="ignore", invalid="ignore"):
        m = np.where(prod > 0.0, 2.0 * prod / (d + d_prev), 0.0)
    return m


def hermite_cell_coefficients(y: np.ndarray, m: np.ndarray) -> np.ndarray:
    """Cubic coefficients (c0, c1, c2, c3) of each periodic Hermite cell, stacked on axis -1.

    Cell k from y_k to y_{k+1} with end slopes m_k, m_{k+1} (per cell width):
    c0 = y_k, c1 = m_k, c2 = 3 (y_{k+1} - y_k) - 2 m_k - m_{k+1},
    c3 = 2 (y_k - y_{k+1}) + m_k + m_{k+1}.
    """
    y1 = np.roll(y, -1, axis=-1)
    m1 = np.roll(m, -1, axis=-1)
    dy = y1 - y
    return np.stack([y, m, 3.0 * dy - 2.0 * m - m1, -2.0 * dy + m + m1], axis=-1)


class Polar:
    """Airfoil polar at one Reynolds number, extended to +/-180 deg, C1 and 2 pi-periodic.

    Build with :func:`load_polar` (CSV file or bundled name) or :meth:`from_table`.
    Attributes: ``reynolds`` [-], ``source``, ``name``, ``metadata`` (header strings),
    ``alpha_deg``, ``cl_table``, ``cd_table`` (tabulated, un-extended), ``cm_table`` or None,
    ``aspect_ratio``, ``cd_max`` (Viterna Cd_max used).
    """

    __slots__ = (
        "alpha_deg",
        "cl_table",
        "cd_table",
        "cm_table",
        "aspect_ratio",
        "cd_max",
        "reynolds",
        "source",
        "name",
        "metadata",
        "_coef",
    )

    def __init__(
        self,
        alpha_deg,
        cl,
        cd,
        *,
        aspect_ratio: float,
        reynolds: float = float("nan"),
        source: str = "from_table",
        name: str = "table",
        metadata: dict[str, str] | None = None,
        cm=None,
    ):
        alpha_deg = _as_vector(alpha_deg, "alpha_deg")
        cl = _as_vector(cl, "cl")
        cd = _as_vector(cd, "cd")
        n = alpha_deg.size
        if cl.size != n or cd.size != n:
            raise ConfigError(
                f"cl ({cl.size}) and cd ({cd.size}) must have as many values as alpha_deg ({n})"
            )
        if n < 5:
            raise ConfigError(f"alpha_deg: {n} points, at least 5 are required")
        if np.any(np.diff(alpha_deg) <= 0.0):
            k = int(np.argmax(np.diff(alpha_deg) <= 0.0)) + 1
            raise ConfigError(
                f"alpha_deg[{k}] = {alpha_deg[k]:g}: alpha must be strictly increasing"
            )
        if alpha_deg[0] < -180.0 or alpha_deg[-1] > 180.0:
            raise ConfigError(
                f"alpha_deg spans [{alpha_deg[0]:g}, {alpha_deg[-1]:g}], must lie in [-180, 180]"
            )
        if np.any(cd <= 0.0):
            k = int(np.argmax(cd <= 0.0))
            raise ConfigError(f"cd[{k}] = {cd[k]:g} must be > 0")
        reynolds = float(reynolds)
        if not (math.isnan(reynolds) or reynolds > 0.0) or math.isinf(reynolds):
            raise ConfigError(f"reynolds = {reynolds!r} must be a positive number")
        cd_max = max(viterna_cd_max(aspect_ratio), float(cd.max()))

        full = alpha_deg[0] <= -180.0 + 1e-9 and alpha_deg[-1] >= 180.0 - 1e-9
        if not full and not (-90.0 < alpha_deg[0] < 0.0 < alpha_deg[-1] < 90.0):
            raise ConfigError(
                f"alpha_deg spans [{alpha_deg[0]:g}, {alpha_deg[-1]:g}]: for the Viterna "
                "extension the first value must lie in (-90, 0) and the last in (0, 90) deg "
                "(or the table must span the full [-180, 180])"
            )
        self.alpha_deg = alpha_deg
        self.cl_table = cl
        self.cd_table = cd
        self.cm_table = None if cm is None else _as_vector(cm, "cm")
        self.aspect_ratio = float(aspect_ratio)
        self.cd_max = cd_max
        self.reynolds = reynolds
        self.source = str(source)
        self.name = str(name)
        self.metadata = (
            dict(metadata)
            if metadata is not None
            else {
                "reynolds": f"{reynolds:g}",
                "source": self.source,
            }
        )
        for arr in (self.alpha_deg, self.cl_table, self.cd_table):
            arr.setflags(write=False)

        alpha_tab = np.deg2rad(alpha_deg)
        pchip_cl = PchipInterpolator(alpha_tab, cl, extrapolate=True)
        pchip_cd = PchipInterpolator(alpha_tab, cd, extrapolate=True)

        def inside(a):
            return pchip_cl(a), pchip_cd(a)

        grid = -math.pi + _H * np.arange(_N_GRID)
        if full:
            cl_g, cd_g = inside(grid)
        else:
            cl_g, cd_g = extend_polar(grid, alpha_tab, cl, cd, cd_max, inside)
        y = np.stack([cl_g, cd_g])  # (2, N)
        coef = hermite_cell_coefficients(y, periodic_pchip_slopes(y))  # (2, N, 4)
        # one row of 8 per cell (cl c0..c3, cd c0..c3): a lookup is a single gather
        self._coef = np.ascontiguousarray(np.concatenate([coef[0], coef[1]], axis=1))
        self._coef.setflags(write=False)

    @classmethod
    def from_table(cls, alpha_deg, cl, cd, **kw) -> Polar:
        """Build a polar from arrays (alpha in degrees): the constructor by name, with its
        keywords (``aspect_ratio`` required; ``reynolds`` NaN means unknown). Validation
        errors are ConfigError naming the field and allowed range."""
        return cls(alpha_deg, cl, cd, **kw)

    def _cells(self, alpha):
        """Cell rows (..., 8) and in-cell position s in [0, 1) for ``alpha`` [rad], any real.

        t = (alpha + pi) / h, k = floor(t) taken modulo N (periodic wrap), s = t - floor(t).
        NaN or infinite alpha gives NaN coefficients.
        """
        t = np.asarray(alpha, dtype=float) * _INV_H
        t += _OFFSET
        fl = np.floor(t)
        s = t - fl
        k = fl.astype(np.intp)
        if k.size and (k.min() < 0 or k.max() >= _N_GRID):  # slow path: outside [-pi, pi)
            k = np.remainder(k, _N_GRID, out=k) if k.ndim else k % _N_GRID
        return self._coef.take(k, axis=0), s

    def coefficients(self, alpha):
        """Section lift and drag coefficients (cl, cd) at angle of attack ``alpha`` [rad].

        ``alpha``: float or array of any shape, any real value (periodic, period 2 pi).
        Returns two arrays of the shape of ``alpha``. C1 periodic PCHIP (module docstring).
        """
        c, s = self._cells(alpha)
        cl = c[..., 3] * s
        cl += c[..., 2]
        cl *= s
        cl += c[..., 1]
        cl *= s
        cl += c[..., 0]
        cd = c[..., 7] * s
        cd += c[..., 6]
        cd *= s
        cd += c[..., 5]
        cd *= s
        cd += c[..., 4]
        return cl, cd

    def cl_cd_slopes(self, alpha):
        """Derivatives (dcl/dalpha, dcd/dalpha) [1/rad] at ``alpha`` [rad], shape of alpha.

        d/dalpha of c0 + s (c1 + s (c2 + s c3)) with s = (alpha + pi)/h - k:
        (c1 + s (2 c2 + 3 s c3)) / h.
        """
        c, s = self._cells(alpha)
        dcl = (c[..., 1] + s * (2.0 * c[..., 2] + 3.0 * s * c[..., 3])) * _INV_H
        dcd = (c[..., 5] + s * (2.0 * c[..., 6] + 3.0 * s * c[..., 7])) * _INV_H
        return dcl, dcd

    def __repr__(self) -> str:
        return (
            f"Polar(name={self.name!r}, reynolds={self.reynolds:g}, "
            f"alpha_deg=[{self.alpha_deg[0]:g}, {self.alpha_deg[-1]:g}], "
            f"aspect_ratio={self.aspect_ratio:g}, cd_max={self.cd_max:.4g})"
        )


def _as_vector(x, field: str) -> np.ndarray:
    try:
        arr = np.array(x, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ConfigError(f"{field}: values must be numbers") from None
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{field}: values must be finite")
    return arr


def _bundled_dir():
    return resources.files("ductuav") / "data" / "polars"


def bundled_polar_names() -> list[str]:
    """Names (file stems) of the polars shipped in ``ductuav/data/polars``."""
    try:
        entries = list(_bundled_dir().iterdir())
    except (FileNotFoundError, NotADirectoryError):
        return []
    return sorted(e.name[:-4] for e in entries if e.name.endswith(".csv"))


def _is_bare_name(ref) -> bool:
    if not isinstance(ref, str):
        return False
    return bool(ref) and not ref.endswith(".csv") and "/" not in ref and "\\" not in ref


def load_polar(ref: str | Path, aspect_ratio: float, base_dir: Path | None = None) -> Polar:
    """Load a CSV polar and extend it (Viterna, Cd_max = 1.11 + 0.018 ``aspect_ratio``).

    ``ref``: a bare name such as ``"d1a_blended"`` selects the bundled
    ``ductuav/data/polars/<name>.csv``; anything else is a path, relative paths resolved
    against ``base_dir`` (default: the current directory). A missing file raises ConfigError
    naming the path and listing the bundled names.
    """
    if _is_bare_name(ref):
        with resources.as_file(_bundled_dir() / f"{ref}.csv") as p:
            path = Path(p)
            if not path.is_file():
                raise ConfigError(
                    f"polar '{ref}': no bundled file {path}; bundled polars: "
                    f"{', '.join(bundled_polar_names()) or '(none)'}"
                )
            table = read_polar_csv(path)
    else:
        path = Path(ref)
        if not path.is_absolute() and base_dir is not None:
            path = Path(base_dir) / path
        if not path.is_file():
            raise ConfigError(
                f"polar file {path} not found; bundled polars (use the bare name): "
                f"{', '.join(bundled_polar_names()) or '(none)'}"
            )
        table = read_polar_csv(path)
    try:
        return Polar.from_table(
            table.alpha_deg,
            table.cl,
            table.cd,
            aspect_ratio=aspect_ratio,
            reynolds=table.reynolds,
            source=table.source,
            name=path.stem,
            metadata=table.metadata,
            cm=table.cm,
        )
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
