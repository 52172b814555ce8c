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
from .csvpolar import PolarFile, read_polar_csv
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


def _cell_index(alpha):
    """Cell index k and in-cell position s in [0, 1) for ``alpha`` [rad], any real.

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
    return k, s


def _horner(c, s, o):
    """c_o + s (c_{o+1} + s (c_{o+2} + s c_{o+3})) over the last axis of ``c``, in place."""
    y = c[..., o + 3] * s
    y += c[..., o + 2]
    y *= s
    y += c[..., o + 1]
    y *= s
    y += c[..., o]
    return y


def _cubic_values(c, s):
    """(cl, cd) of cell rows ``c`` (..., 8) (cl c0..c3, cd c0..c3) at in-cell position s."""
    return _horner(c, s, 0), _horner(c, s, 4)


def _cubic_slopes(c, s):
    """d/dalpha of :func:`_cubic_values`: (c1 + s (2 c2 + 3 s c3)) / h for cl and cd."""
    dcl = (c[..., 1] + s * (2.0 * c[..., 2] + 3.0 * s * c[..., 3])) * _INV_H
    dcd = (c[..., 5] + s * (2.0 * c[..., 6] + 3.0 * s * c[..., 7])) * _INV_H
    return dcl, dcd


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
        """Cell rows (..., 8) and in-cell position s for ``alpha`` [rad] (:func:`_cell_index`)."""
        k, s = _cell_index(alpha)
        return self._coef.take(k, axis=0), s

    def coefficients(self, alpha, reynolds=None):
        """Section lift and drag coefficients (cl, cd) at angle of attack ``alpha`` [rad].

        ``alpha``: float or array of any shape, any real value (periodic, period 2 pi).
        ``reynolds`` is accepted for the interface of :class:`ReynoldsPolar` and ignored: this
        polar holds one Reynolds number. Returns two arrays of the shape of ``alpha``. C1
        periodic PCHIP (module docstring).
        """
        return _cubic_values(*self._cells(alpha))

    def cl_cd_slopes(self, alpha, reynolds=None):
        """Derivatives (dcl/dalpha, dcd/dalpha) [1/rad] at ``alpha`` [rad], shape of alpha.

        d/dalpha of c0 + s (c1 + s (c2 + s c3)) with s = (alpha + pi)/h - k:
        (c1 + s (2 c2 + 3 s c3)) / h. ``reynolds`` is ignored (one Reynolds number).
        """
        return _cubic_slopes(*self._cells(alpha))

    def __repr__(self) -> str:
        return (
            f"Polar(name={self.name!r}, reynolds={self.reynolds:g}, "
            f"alpha_deg=[{self.alpha_deg[0]:g}, {self.alpha_deg[-1]:g}], "
            f"aspect_ratio={self.aspect_ratio:g}, cd_max={self.cd_max:.4g})"
        )


class ReynoldsPolar:
    """Airfoil polar over (alpha, Re): one :class:`Polar` per Reynolds number, C1 in ln Re.

    Each level is a complete :class:`Polar` of its own table (own Viterna extension to
    +/-180 deg, own periodic PCHIP in alpha). Between levels, at x = ln Re, a cubic Hermite
    interpolant per alpha:

        y(alpha, x) = h00(t) y_j + h01(t) y_{j+1} + h_j (h10(t) m_j + h11(t) m_{j+1}),
        t = (x - x_j) / h_j,  h_j = x_{j+1} - x_j,  x_j <= x < x_{j+1},

    with node slopes m_i from the parabola through the neighbouring levels (Bessel slopes,
    de Boor 1978), m_i = (h_i d_{i-1} + h_{i-1} d_i) / (h_{i-1} + h_i), d_i = (y_{i+1} - y_i)
    / h_i, and m = 0 at the first and last level, where Re is clamped to the tabulated range
    (constant beyond it). The slopes are linear in the level values, so y is a weighted sum
    sum_k w_k(x) y_k(alpha): C1 in ln Re (C1 across the clamp, m = 0 there) and C1, 2 pi
    periodic in alpha, and it reproduces each level exactly at its own Re. Two levels give a
    smoothstep blend.

    ``reynolds`` is the reference Re: the one :meth:`coefficients` uses when no local Re is
    given (e.g. the OpenFOAM rotorDisk export, whose profiles hold one Re).
    """

    __slots__ = ("levels", "reynolds_levels", "reynolds", "name", "source", "metadata",
                 "aspect_ratio", "_x", "_slope", "_coef", "_n")

    def __init__(self, levels, *, reynolds: float, name: str = "table",
                 source: str = "from_table", metadata: dict[str, str] | None = None):
        levels = tuple(levels)
        if len(levels) < 2:
            raise ConfigError(f"a ReynoldsPolar needs at least 2 levels, got {len(levels)}")
        re = np.array([p.reynolds for p in levels], dtype=float)
        if not (np.all(np.isfinite(re)) and np.all(re > 0.0) and np.all(np.diff(re) > 0.0)):
            raise ConfigError(f"level reynolds {re.tolist()}: must be positive and increasing")
        if not re[0] <= float(reynolds) <= re[-1]:
            raise ConfigError(f"reynolds = {reynolds!r} (reference) outside the levels' "
                              f"range [{re[0]:g}, {re[-1]:g}]")
        ar = {p.aspect_ratio for p in levels}
        if len(ar) != 1:
            raise ConfigError(f"levels have different aspect ratios {sorted(ar)}")
        self.levels = levels
        self.reynolds_levels = re
        self.reynolds = float(reynolds)
        self.name, self.source = str(name), str(source)
        self.metadata = dict(metadata) if metadata is not None else {
            "reynolds": f"{reynolds:g}", "source": self.source}
        self.aspect_ratio = levels[0].aspect_ratio
        self._x = np.log(re)
        self._slope = bessel_slope_matrix(self._x)
        # (N n_re, 8), cell-major: the levels of one alpha cell are adjacent in memory
        self._coef = np.stack([p._coef for p in levels], axis=1).reshape(-1, 8)
        self._n = len(levels)
        for arr in (self.reynolds_levels, self._x, self._slope, self._coef):
            arr.setflags(write=False)

    @property
    def cd_max(self) -> float:
        """Viterna Cd_max of the reference level (the nearest in ln Re)."""
        return self.levels[int(np.argmin(np.abs(self._x - np.log(self.reynolds))))].cd_max

    def weights(self, reynolds):
        """Levels (4, ...) and their weights (4, ...) at ``reynolds`` (clamped): y(alpha, Re)
        = sum_i w_i y_{level_i}(alpha); the weights sum to 1. See :func:`hermite_band`."""
        x = np.log(np.clip(np.asarray(reynolds, dtype=float), self.reynolds_levels[0],
                           self.reynolds_levels[-1]))
        return hermite_band(self._x, self._slope, x)

    def _levels_at(self, alpha, reynolds, cubic):
        re = self.reynolds if reynolds is None else reynolds
        alpha, re = np.broadcast_arrays(np.asarray(alpha, dtype=float),
                                        np.asarray(re, dtype=float))
        k, s = _cell_index(alpha)
        level, w = self.weights(re)
        rows = self._coef.take(k * self._n + level, axis=0)  # (4, ..., 8)
        y_cl, y_cd = cubic(rows, s)  # (4, ...) each
        return (w * y_cl).sum(axis=0), (w * y_cd).sum(axis=0)

    def coefficients(self, alpha, reynolds=None):
        """Section (cl, cd) at ``alpha`` [rad] and Reynolds number ``reynolds`` [-].

        ``alpha`` and ``reynolds`` broadcast together (any real alpha, periodic; Re clamped
        to the tabulated range); ``reynolds`` None is the reference Re. Class docstring.
        """
        return self._levels_at(alpha, reynolds, _cubic_values)

    def cl_cd_slopes(self, alpha, reynolds=None):
        """(dcl/dalpha, dcd/dalpha) [1/rad] at fixed Re: the weighted level slopes."""
        return self._levels_at(alpha, reynolds, _cubic_slopes)

    def __repr__(self) -> str:
        return (f"ReynoldsPolar(name={self.name!r}, reynolds={self.reynolds:g}, levels="
                f"[{', '.join(f'{r:g}' for r in self.reynolds_levels)}])")


def bessel_slope_matrix(x: np.ndarray) -> np.ndarray:
    """Rows (a_i, b_i, c_i), shape (n, 3), of the Bessel (three-point parabola) node slopes
    m_i = a_i y_{i-1} + b_i y_i + c_i y_{i+1} at the increasing nodes ``x``; zero at the first
    and last node (clamped ends). See :class:`ReynoldsPolar`."""
    n = x.size
    h = np.diff(x)
    abc = np.zeros((n, 3))
    h0, h1 = h[:-1], h[1:]
    abc[1:-1, 0] = -h1 / (h0 * (h0 + h1))
    abc[1:-1, 2] = h0 / (h1 * (h0 + h1))
    abc[1:-1, 1] = -(abc[1:-1, 0] + abc[1:-1, 2])
    return abc


def hermite_band(xn: np.ndarray, abc: np.ndarray, x):
    """Node indices (4, ...) = j-1 .. j+2 (clipped) and weights (4, ...) of the cubic Hermite
    interpolant on nodes ``xn`` with slopes from ``abc`` (:func:`bessel_slope_matrix`), at
    ``x`` in [xn[0], xn[-1]], x_j <= x < x_{j+1}:

        y = h00 y_j + h01 y_{j+1} + h_j (h10 m_j + h11 m_{j+1}),   m from ``abc``,
        h00 = 2t^3 - 3t^2 + 1, h01 = 3t^2 - 2t^3, h10 = t^3 - 2t^2 + t, h11 = t^3 - t^2.
    """
    x = np.asarray(x, dtype=float)
    n = xn.size
    j = np.clip(np.searchsorted(xn, x, side="right") - 1, 0, n - 2)
    hj = xn[j + 1] - xn[j]
    t = (x - xn[j]) / hj
    t2, t3 = t * t, t * t * t
    h00, h01 = 2.0 * t3 - 3.0 * t2 + 1.0, 3.0 * t2 - 2.0 * t3
    h10, h11 = (t3 - 2.0 * t2 + t) * hj, (t3 - t2) * hj
    a0, b0, c0 = np.moveaxis(abc[j], -1, 0)
    a1, b1, c1 = np.moveaxis(abc[j + 1], -1, 0)
    w = np.stack([h10 * a0, h00 + h10 * b0 + h11 * a1, h01 + h10 * c0 + h11 * b1, h11 * c1])
    level = np.clip(j + np.arange(-1, 3).reshape((4,) + (1,) * j.ndim), 0, n - 1)
    return level, w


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


def load_polar(ref: str | Path, aspect_ratio: float,
               base_dir: Path | None = None) -> Polar | ReynoldsPolar:
    """Load a CSV polar and extend it (Viterna, Cd_max = 1.11 + 0.018 ``aspect_ratio``).

    ``ref``: a bare name such as ``"d1a_blended"`` selects the bundled
    ``ductuav/data/polars/<name>.csv``; anything else is a path, relative paths resolved
    against ``base_dir`` (default: the current directory). A missing file raises ConfigError
    naming the path and listing the bundled names. A file with a ``reynolds`` column gives a
    :class:`ReynoldsPolar` (each Reynolds number extended on its own), any other a
    :class:`Polar`.
    """
    path, parsed = _read_polar_file(ref, base_dir)
    try:
        levels = [Polar.from_table(t.alpha_deg, t.cl, t.cd, aspect_ratio=aspect_ratio,
                                   reynolds=t.reynolds, source=t.source, name=path.stem,
                                   metadata=t.metadata, cm=t.cm) for t in parsed.blocks]
        if not parsed.multi_re:
            return levels[0]
        return ReynoldsPolar(levels, reynolds=parsed.reynolds, name=path.stem,
                             source=parsed.source, metadata=parsed.metadata)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def _read_polar_file(ref, base_dir) -> tuple[Path, PolarFile]:
    """The path a polar reference names (bundled name or file) and its parsed content."""
    if _is_bare_name(ref):
        with resources.as_file(_bundled_dir() / f"{ref}.csv") as p:
            path = Path(p)
            if not path.is_file():
                raise ConfigError(
                    f"polar '{ref}': no bundled file {path}; bundled polars: "
                    f"{', '.join(bundled_polar_names()) or '(none)'}"
                )
            return path, read_polar_csv(path)
    path = Path(ref)
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    if not path.is_file():
        raise ConfigError(
            f"polar file {path} not found; bundled polars (use the bare name): "
            f"{', '.join(bundled_polar_names()) or '(none)'}"
        )
    return path, read_polar_csv(path)
