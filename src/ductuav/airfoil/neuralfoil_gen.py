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


def generate_neuralfoil_polar(
    airfoil_name: str,
    reynolds: float = 7e4,
    n_crit: float = 9.0,
    model_size: str = "xxlarge",
    alpha_deg=None,
    extra_metadata: dict[str, str] | None = None,
) -> str:
    """CSV text (alpha_deg,cl,cd,cm) of NeuralFoil's polar of ``airfoil_name`` at ``reynolds``.

    ``alpha_deg`` defaults to -20..+20 deg in 0.5 deg steps; ``n_crit`` is the e^N transition
    amplification factor; ``model_size`` one of MODEL_SIZES. Raises ImportError with the install
    hint if neuralfoil/aerosandbox are missing, ConfigError on bad arguments.
    """
    if alpha_deg is None:
        alpha_deg = np.arange(-20.0, 20.5, 0.5)
    alpha_deg = np.asarray(alpha_deg, dtype=float)
    if model_size not in MODEL_SIZES:
        raise ConfigError(f"model_size {model_size!r}: allowed {', '.join(MODEL_SIZES)}")
    if not (np.isfinite(reynolds) and reynolds > 0):
        raise ConfigError(f"reynolds = {reynolds!r} must be a positive number")
    if not (0.0 < n_crit <= 20.0):
        raise ConfigError(f"n_crit = {n_crit!r} outside the allowed range (0, 20]")
    nf, asb = _import_backends()
    try:
        airfoil = asb.Airfoil(airfoil_name)
    except Exception as exc:  # aerosandbox raises various types for unknown names
        raise ConfigError(f"airfoil {airfoil_name!r} not known to aerosandbox ({exc})") from exc
    if airfoil.coordinates is None:
        raise ConfigError(f"airfoil {airfoil_name!r}: aerosandbox has no coordinates for it")
    aero = nf.get_aero_from_airfoil(
        airfoil, alpha=alpha_deg, Re=float(reynolds), n_crit=float(n_crit), model_size=model_size
    )
    cl = np.asarray(aero["CL"], dtype=float)
    cd = np.asarray(aero["CD"], dtype=float)
    cm = np.asarray(aero["CM"], dtype=float)
    conf = np.asarray(aero["analysis_confidence"], dtype=float)
    k = int(np.argmax(cl))
    meta: dict[str, object] = {
        "reynolds": f"{reynolds:.0f}",
        "source": f"NeuralFoil {_version('neuralfoil')} ({model_size}) on aerosandbox "
        f"airfoil '{airfoil_name}', n_crit {n_crit:g}",
        "airfoil": airfoil_name,
        "n_crit": f"{n_crit:g}",
        "model_size": model_size,
        "neuralfoil_version": _version("neuralfoil"),
        "aerosandbox_version": _version("aerosandbox"),
        "generator": "ductuav.airfoil.neuralfoil_gen.generate_neuralfoil_polar",
        "min_analysis_confidence": f"{conf.min():.3f}",
        "neuralfoil_cl_max": f"{cl[k]:.4f} at {alpha_deg[k]:g} deg",
        "neuralfoil_cd_min": f"{cd.min():.5f}",
    }
    meta.update(extra_metadata or {})
    return format_polar_csv(alpha_deg, cl, cd, meta, cm=cm)


def write_polar_csv(path: str | Path, airfoil_name: str, **kwargs) -> Path:
    """Generate with :func:`generate_neuralfoil_polar` and write ``path`` atomically."""
    return write_text_atomic(path, generate_neuralfoil_polar(airfoil_name, **kwargs))


def polar_cli(
    airfoil: str,
    out: str | Path,
    reynolds: float = 7e4,
    n_crit: float = 9.0,
    model_size: str = "xxlarge",
) -> Path:
    """Entry point for ``ductuav polar --airfoil NAME --out FILE``; returns the written path."""
    return write_polar_csv(out, airfoil, reynolds=reynolds, n_crit=n_crit, model_size=model_size)
