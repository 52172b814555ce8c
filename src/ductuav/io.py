"""Output files: provenance, JSON cleaning, CSV/netCDF writers and atomic result folders.

The ground floor of the output layer (standard library; numpy and scipy imported where used, so
that the command line can import this module before any work; nothing here imports another
ductuav package except :mod:`errors`). Every result a command writes goes through it:

- :func:`check_out_dir` / :func:`check_out_file` validate ``--out`` *before* any computation
  (creatable, writable, not an existing file; an existing folder is replaced only when it is
  empty or holds a ``run.json``, i.e. an earlier ductuav result) and raise a one-line
  :class:`~ductuav.errors.ConfigError` naming the option, the path and the reason.
- :func:`result_folder` writes a whole folder atomically: into a sibling temporary folder, then
  ``run.json`` (the writer's metadata plus ``files``: every file's relative path and sha256),
  fsync of every file and folder, and a rename onto the final path (an exchange where the
  folder exists). An exception or Ctrl-C on the way removes the temporary folder: the previous
  results stay as they were and no partial file is left. OS errors become
  :class:`~ductuav.errors.OutputError` (one line: the final path, the file, the reason).
- :func:`atomic_path` / :func:`write_text_atomic`: the same for one file.

Display units (degrees, RPM) exist only in what the callers put into the columns they write.
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import math
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from .errors import ConfigError, OutputError

if TYPE_CHECKING:
    import numpy as np

RUN_JSON = "run.json"


# --- JSON ---------------------------------------------------------------------------------------
def json_clean(obj):
    """JSON-able copy: numpy scalars to Python, NaN/inf to null, tuples to lists."""
    import numpy as np  # here: the command line imports io cheaply
    if isinstance(obj, dict):
        return {str(k): json_clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_clean(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def dumps_json(obj, indent: int | None = 2) -> str:
    """``json.dumps`` of :func:`json_clean` (strict JSON: no NaN)."""
    return json.dumps(json_clean(obj), indent=indent, allow_nan=False)


def provenance(model) -> dict:
    """Package version, table and vehicle files with their hashes, of a FlightModel-like object
    (``model.table.source``, ``.attrs``; ``model.vehicle.source``, ``.sha256``)."""
    from . import __version__
    tab = model.table
    return {"ductuav_version": __version__, "table": tab.source,
            "table_data_sha256": tab.attrs.get("data_sha256", ""),
            "table_content_sha256": tab.attrs.get("content_sha256", ""),
            "vehicle": model.vehicle.source, "vehicle_sha256": model.vehicle.sha256,
            "accepted_table_mismatch": list(getattr(model, "accepted_table_mismatch", ())),
            "body_lateral": getattr(model, "body_lateral", "table"),
            "air_density_kg_m3": float(getattr(model, "rho", tab.rho))}


def pyplot():
    """matplotlib's pyplot on the non-interactive Agg backend (imported on first use)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


# --- checks before the work ---------------------------------------------------------------------
def _probe_parent(p: Path, option: str) -> None:
    """Create ``p``'s parent folders and a probe folder beside ``p`` (then remove it)."""
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        os.rmdir(tempfile.mkdtemp(prefix=f".{p.name}.", suffix=".probe", dir=p.parent))
    except OSError as exc:
        raise ConfigError(f"{option} {p}: cannot write in {p.parent} "
                          f"({exc.strerror or exc})") from None


def check_out_dir(path, option: str = "--out") -> Path:
    """Validate a result folder before the work: not a file, its parent writable, and, if it
    exists, empty or an earlier result (holds ``run.json``). Returns the path."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ConfigError(f"{option} {p}: is an existing file; give a folder")
    if p.is_dir() and any(p.iterdir()) and not (p / RUN_JSON).is_file():
        raise ConfigError(f"{option} {p}: holds files that are not a ductuav result (no "
                          f"{RUN_JSON}); give a new or empty folder")
    _probe_parent(p, option)
    return p


def check_export_dir(out, force: bool, what: str = "export") -> Path:
    """Validate an exported case folder (an OpenFOAM case, a JSBSim aircraft) before the
    work: its parent exists and is writable, and it is absent, empty, or ``force`` is given.
    Returns the absolute path."""
    p = Path(out).absolute()
    if not p.parent.is_dir():
        raise ConfigError(f"{what}: the parent folder {p.parent} does not exist")
    if not os.access(p.parent, os.W_OK | os.X_OK):
        raise ConfigError(f"{what}: the folder {p.parent} is not writable")
    if p.exists() and not p.is_dir():
        raise ConfigError(f"{what}: {p} exists and is not a folder")
    if p.is_dir() and any(p.iterdir()) and not force:
        raise ConfigError(f"{what}: {p} exists and is not empty (use --force to replace it)")
    return p


def check_out_file(path, option: str = "--out") -> Path:
    """Validate an output file before the work: not a folder, its folder writable."""
    p = Path(path)
    if p.is_dir():
        raise ConfigError(f"{option} {p}: is a folder; give a file name")
    _probe_parent(p, option)
    return p


# --- single files -------------------------------------------------------------------------------
def _fsync_path(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextmanager
def atomic_path(path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success fsync it and ``os.replace`` it onto
    ``path``, on any exception remove it (``path`` keeps its previous content)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        _fsync_path(tmp)
        os.replace(tmp, p)
    finally:
        tmp.unlink(missing_ok=True)


def write_text_atomic(path, text: str) -> Path:
    """Write ``text`` (UTF-8, ``\\n`` line ends) to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8", newline="\n")
    return Path(path)


def write_json(path, obj, indent: int | None = 1) -> Path:
    """``obj`` cleaned by :func:`json_clean` as JSON in ``path`` (plain write: use it inside a
    :func:`result_folder` or on a temporary path)."""
    p = Path(path)
    p.write_text(dumps_json(obj, indent) + "\n")
    return p


def write_csv(path, columns: dict[str, np.ndarray], *, append: bool = False) -> Path:
    """One column per key (the key is the header, units in the name), 10 significant digits.
    ``append``: add the rows to an existing file (no header; the caller keeps the columns).
    Plain write: use it inside a :func:`result_folder`."""
    import numpy as np
    p = Path(path)
    names = list(columns)
    arr = np.column_stack([np.asarray(columns[k], float) for k in names])
    with p.open("a" if append else "w") as f:
        if not append:
            f.write(",".join(names) + "\n")
        for i in range(0, arr.shape[0], CSV_BLOCK_ROWS):
            np.savetxt(f, arr[i:i + CSV_BLOCK_ROWS], fmt="%.10g", delimiter=",")
    return p


#: rows formatted per block by :func:`write_csv` (numpy's savetxt: ~3x faster than a csv
#: writer row by row, the same text)
CSV_BLOCK_ROWS = 10_000


def write_netcdf(path, sizes: dict[str, int], variables: dict[str, np.ndarray],
                 dims: dict[str, tuple[str, ...]], attrs: dict[str, str],
                 var_attrs: dict[str, dict[str, str]]) -> Path:
    """A netCDF-3 classic file written atomically: global ``attrs`` (as strings, sorted), the
    dimensions ``sizes`` (in order), each variable with its ``dims`` and ``var_attrs``."""
    from scipy.io import netcdf_file
    with atomic_path(path) as tmp:
        f = netcdf_file(tmp, "w", version=1)
        try:
            for n, v in sorted(attrs.items()):
                setattr(f, n, str(v))
            for d, n in sizes.items():
                f.createDimension(d, n)
            for name, data in variables.items():
                v = f.createVariable(name, data.dtype, dims[name])
                v[...] = data
                for an, av in var_attrs.get(name, {}).items():
                    setattr(v, an, av)
            f.flush()
        finally:
            f.close()
    return Path(path)


def sha256_file(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


# --- result folders -----------------------------------------------------------------------------
class ResultFolder:
    """The temporary folder a :func:`result_folder` block writes into.

    ``path``: where to write now; ``final``: where the folder will be; ``meta``: the dict
    written to ``run.json`` (``files`` is added on commit). ``folder / "name"`` is a path in it.
    """

    def __init__(self, path: Path, final: Path):
        self.path, self.final, self.meta = path, final, {}
        self.files: list[Path] = []

    def __truediv__(self, name) -> Path:
        return self.path / name

    def _commit(self) -> None:
        files = sorted(f for f in self.path.rglob("*")
                       if f.is_file() and f != self.path / RUN_JSON)
        manifest = {**self.meta, "files": {
            f.relative_to(self.path).as_posix(): sha256_file(f) for f in files}}
        write_json(self.path / RUN_JSON, manifest)
        for f in [*files, self.path / RUN_JSON]:
            _fsync_path(f)
        for d in sorted({f.parent for f in files} | {self.path}, reverse=True):
            _fsync_path(d)
        self.files = [self.final / f.relative_to(self.path) for f in files]
        self.files.append(self.final / RUN_JSON)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux ``renameat2(RENAME_EXCHANGE)``); False where the
    system does not offer it."""
    fn = getattr(ctypes.CDLL(None, use_errno=True), "renameat2", None)
    if fn is None:
        return False
    at_fdcwd, rename_exchange = -100, 2
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (38, 22, 95):                  # ENOSYS, EINVAL, EOPNOTSUPP: not supported here
        return False
    raise OSError(err, os.strerror(err), str(b))


def replace_folder(tmp: Path, final: Path) -> None:
    """Rename ``tmp`` onto ``final``; an existing ``final`` ends up in ``tmp`` (to remove)."""
    if not final.exists():
        os.rename(tmp, final)
    elif not _exchange(tmp, final):
        old = Path(tempfile.mkdtemp(prefix=f".{final.name}.", suffix=".old", dir=final.parent))
        os.rename(final, old / "x")
        os.rename(tmp, final)
        os.rename(old, tmp)
    _fsync_path(final.parent)


def write_export_folder(out: Path, writers: dict, what: str) -> None:
    """Fill a temporary sibling of ``out`` ({relative path: writer(path)}, in order), then
    rename it onto ``out`` (replacing an old one): no half-written folder is left. An OSError
    becomes a one-line ConfigError naming ``what`` and ``out``. Check ``out`` first with
    :func:`check_export_dir`."""
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        for rel, writer in writers.items():
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            writer(tmp / rel)
        replace_folder(tmp, out)
    except OSError as exc:
        raise ConfigError(f"{what}: cannot write {out}: {exc}") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


@contextmanager
def result_folder(out) -> Iterator[ResultFolder]:
    """Write a result folder atomically (see the module docstring)::

        with result_folder(args.out) as folder:
            write_csv(folder / "results.csv", cols)
            folder.meta.update(provenance(model))
        folder.files            # final paths, run.json last
    """
    final = check_out_dir(out).absolute()
    tmp = Path(tempfile.mkdtemp(prefix=f".{final.name}.", suffix=".tmp", dir=final.parent))
    folder = ResultFolder(tmp, final)
    try:
        yield folder
        folder._commit()
        replace_folder(tmp, final)
    except OSError as exc:
        where = str(exc.filename or "").replace(str(tmp), str(final))
        raise OutputError(f"{final}: could not write {where or 'the results'} "
                          f"({exc.strerror or exc}); the previous content is unchanged"
                          ) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
