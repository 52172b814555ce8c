"""Generate CSV polars with NeuralFoil (optional extra: ``pip install 'ductuav[polars]'``).

NeuralFoil (Sharpe & Hansman, MIT; a neural surrogate of XFOIL trained on ~1e7 XFOIL runs)
is called on the airfoil coordinates from AeroSandbox's airfoil database
(``aerosandbox.Airfoil(name).coordinates``). Output is the CSV format of
:mod:`ductuav.airfoil.csvpolar`, with n_crit, model size, versions and the minimum NeuralFoil
analysis confidence recorded in the header. neuralfoil/aerosandbox are imported lazily so the
package works without them.
"""

from __future__ import annotations

from importlib import metadata as _md
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .csvpolar import format_polar_csv, write_text_atomic

INSTALL_HINT = "pip install 'ductuav[polars]'"
MODEL_SIZES = ("xxsmall", "xsmall", "small", "medium", "large", "xlarge", "xxlarge", "xxxlarge")


def _import_backends():
    try:
        import aerosandbox
        import neuralfoil
    except ImportError as exc:
        raise ImportError(
            f"NeuralFoil polar generation needs neuralfoil and aerosandbox: {INSTALL_HINT} ({exc})"
        ) from exc
    return neuralfoil, aerosandbox


def _version(dist: str) -> str:
    try:
        return _md.version(dist)
    except _md.PackageNotFoundError:
        return "unknown"


DESIGN_REYNOLDS = 7e4  # the thesis's blade Reynolds number (Halwick 2012 sec. 2.2.3)


def reynolds_levels(text: str) -> np.ndarray:
    """``'7e4'`` -> [7e4]; ``'3e4:3e5:N'`` -> N values spaced evenly in ln Re (N >= 2), ends
    included. ConfigError names the allowed forms and range (1e3 .. 1e8)."""
    parts = text.split(":")
    try:
        if len(parts) == 1:
            levels = np.array([float(parts[0])])
        elif len(parts) == 3:
            lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
            if not (n >= 2 and hi > lo):
                raise ValueError
            levels = np.geomspace(lo, hi, n)
        else:
            raise ValueError
    except ValueError:
        raise ConfigError(f"reynolds {text!r}: expected RE or RE_MIN:RE_MAX:N (N >= 2, "
                          "RE_MAX > RE_MIN)") from None
    if not (np.all(np.isfinite(levels)) and levels.min() >= 1e3 and levels.max() <= 1e8):
        raise ConfigError(f"reynolds {text!r}: values must lie in [1e3, 1e8]")
    return levels


def _neuralfoil_level(nf, airfoil, alpha_deg, reynolds, n_crit, model_size):
    aero = nf.get_aero_from_airfoil(airfoil, alpha=alpha_deg, Re=float(reynolds),
                                    n_crit=float(n_crit), model_size=model_size)
    return tuple(np.asarray(aero[k], dtype=float)
                 for k in ("CL", "CD", "CM", "analysis_confidence"))


def generate_neuralfoil_polar(
    airfoil_name: str,
    reynolds=7e4,
    n_crit: float = 9.0,
    model_size: str = "xxlarge",
    alpha_deg=None,
    extra_metadata: dict[str, str] | None = None,
    reference_reynolds: float | None = None,
) -> str:
    """CSV text (alpha_deg,cl,cd,cm) of NeuralFoil's polar of ``airfoil_name`` at ``reynolds``.

    ``reynolds``: one number, or a sequence of 2 or more increasing values, which writes the
    multi-Re format (a ``reynolds`` column, one block per value) with ``reference_reynolds``
    (default: 7e4, the thesis's design Re, clipped into the range) as its header.
    ``alpha_deg`` defaults to -20..+20 deg in 0.5 deg steps; ``n_crit`` is the e^N transition
    amplification factor; ``model_size`` one of MODEL_SIZES. Raises ImportError with the install
    hint if neuralfoil/aerosandbox are missing, ConfigError on bad arguments.
    """
    alpha_deg = np.arange(-20.0, 20.5, 0.5) if alpha_deg is None else np.asarray(alpha_deg,
                                                                                  float)
    levels = np.atleast_1d(np.asarray(reynolds, dtype=float))
    _check_arguments(levels, n_crit, model_size)
    multi = levels.size > 1
    ref = float(levels[0]) if not multi else float(
        np.clip(DESIGN_REYNOLDS if reference_reynolds is None else reference_reynolds,
                levels[0], levels[-1]))
    nf, asb = _import_backends()
    airfoil = _airfoil(asb, airfoil_name)
    out = [_neuralfoil_level(nf, airfoil, alpha_deg, re, n_crit, model_size) for re in levels]
    cl, cd, cm, conf = (np.concatenate([o[k] for o in out]) for k in range(4))
    meta: dict[str, object] = {
        "reynolds": f"{ref:.0f}",
        "source": f"NeuralFoil {_version('neuralfoil')} ({model_size}) on aerosandbox "
        f"airfoil '{airfoil_name}', n_crit {n_crit:g}",
        "airfoil": airfoil_name,
        "n_crit": f"{n_crit:g}",
        "model_size": model_size,
        "neuralfoil_version": _version("neuralfoil"),
        "aerosandbox_version": _version("aerosandbox"),
        "generator": "ductuav.airfoil.neuralfoil_gen.generate_neuralfoil_polar",
        "min_analysis_confidence": f"{conf.min():.3f}",
        "neuralfoil_cl_max": "; ".join(_cl_max_text(o[0], alpha_deg, re, multi)
                                       for o, re in zip(out, levels, strict=True)),
        "neuralfoil_cd_min": f"{cd.min():.5f}",
    }
    if multi:
        meta["reynolds_levels"] = " ".join(f"{re:.0f}" for re in levels)
        meta["reynolds_note"] = ("header reynolds is the reference Re (used where no local Re "
                                 "is known); the reynolds column holds each block's Re")
    meta.update(extra_metadata or {})
    alpha = np.tile(alpha_deg, levels.size)
    re_col = np.repeat(levels, alpha_deg.size) if multi else None
    return format_polar_csv(alpha, cl, cd, meta, cm=cm, reynolds=re_col)


def _cl_max_text(cl, alpha_deg, re, multi):
    k = int(np.argmax(cl))
    return f"{cl[k]:.4f} at {alpha_deg[k]:g} deg" + (f" (Re {re:.0f})" if multi else "")


def _check_arguments(levels, n_crit, model_size):
    if model_size not in MODEL_SIZES:
        raise ConfigError(f"model_size {model_size!r}: allowed {', '.join(MODEL_SIZES)}")
    if not (np.all(np.isfinite(levels)) and np.all(levels > 0)):
        raise ConfigError(f"reynolds = {levels.tolist()!r} must be positive numbers")
    if levels.size > 1 and np.any(np.diff(levels) <= 0):
        raise ConfigError(f"reynolds = {levels.tolist()!r} must be strictly increasing")
    if not (0.0 < n_crit <= 20.0):
        raise ConfigError(f"n_crit = {n_crit!r} outside the allowed range (0, 20]")


def _airfoil(asb, airfoil_name):
    try:
        airfoil = asb.Airfoil(airfoil_name)
    except Exception as exc:  # aerosandbox raises various types for unknown names
        raise ConfigError(f"airfoil {airfoil_name!r} not known to aerosandbox ({exc})") from exc
    if airfoil.coordinates is None:
        raise ConfigError(f"airfoil {airfoil_name!r}: aerosandbox has no coordinates for it")
    return airfoil


def write_polar_csv(path: str | Path, airfoil_name: str, **kwargs) -> Path:
    """Generate with :func:`generate_neuralfoil_polar` and write ``path`` atomically."""
    return write_text_atomic(path, generate_neuralfoil_polar(airfoil_name, **kwargs))


def polar_cli(
    airfoil: str,
    out: str | Path,
    reynolds=7e4,
    n_crit: float = 9.0,
    model_size: str = "xxlarge",
) -> Path:
    """Entry point for ``ductuav polar --airfoil NAME --out FILE [--reynolds RE|LO:HI:N]``;
    ``reynolds`` a number, a sequence or the text :func:`reynolds_levels` reads."""
    if isinstance(reynolds, str):
        reynolds = reynolds_levels(reynolds)
    return write_polar_csv(out, airfoil, reynolds=reynolds, n_crit=n_crit, model_size=model_size)
