"""Read and write the ductuav CSV polar format.

Format (one file = one airfoil at one Reynolds number)::

    # reynolds: 70000
    # source: XFOIL, Halwick 2012 sec. 2.2.3
    # n_crit: 9                      <- any further `key: value` header is kept as metadata
    alpha_deg,cl,cd                  <- column line; `alpha_deg,cl,cd,cm` is also accepted
    -20.0,-0.41,0.21
    ...

* Header lines start with ``#`` and hold ``key: value`` metadata (keys are lower-cased and
  stripped; values are kept as strings). ``reynolds`` (a positive number) and ``source`` are
  required; a ``#`` line without a colon is a plain comment. Blank lines are ignored.
* The first line that is neither blank nor ``#`` is the column line: the names ``alpha_deg``,
  ``cl``, ``cd`` (required) and ``cm`` (optional), each once, in any order.
* Each following line is one row with exactly one value per column: finite numbers, alpha in
  degrees, strictly increasing (no duplicates), within [-180, 180]; ``cd > 0``; at least 5 rows.

Every error is a :class:`~ductuav.errors.ConfigError` naming the file and line number.
"""

from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError

REQUIRED_COLUMNS = ("alpha_deg", "cl", "cd")
OPTIONAL_COLUMNS = ("cm",)
REQUIRED_HEADERS = ("reynolds", "source")
MIN_ROWS = 5


@dataclass(frozen=True)
class PolarTable:
    """Tabulated polar as read from a CSV file (alpha in degrees, un-extended)."""

    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray | None
    reynolds: float
    source: str
    metadata: dict[str, str] = field(default_factory=dict)


def parse_polar_csv(text: str, path: str | Path = "<string>") -> PolarTable:
    """Parse CSV polar ``text`` (see module docstring); ``path`` is used in error messages.

    Raises ConfigError("<path>, line <n>: ...") on any malformed header, column line or row.
    """
    where = str(path)
    metadata: dict[str, str] = {}
    header_line: dict[str, int] = {}
    columns: list[str] | None = None
    column_lineno = 0
    rows: list[list[float]] = []
    row_lines: list[int] = []

    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            body = line[1:].strip()
            if ":" not in body:
                continue  # free comment
            key, _, value = body.partition(":")
            key = key.strip().lower()
            if not key:
                raise ConfigError(f"{where}, line {lineno}: empty header key in {raw!r}")
            if key in metadata:
                raise ConfigError(
                    f"{where}, line {lineno}: header '{key}' repeated "
                    f"(first on line {header_line[key]})"
                )
            metadata[key] = value.strip()
            header_line[key] = lineno
            continue
        if columns is None:
            columns = [c.strip().lower() for c in line.split(",")]
            column_lineno = lineno
            allowed = REQUIRED_COLUMNS + OPTIONAL_COLUMNS
            for name in columns:
                if name not in allowed:
                    raise ConfigError(
                        f"{where}, line {lineno}: unknown column '{name}'; "
                        f"allowed columns are {', '.join(allowed)}"
                    )
            for name in set(columns):
                if columns.count(name) > 1:
                    raise ConfigError(f"{where}, line {lineno}: column '{name}' repeated")
            for name in REQUIRED_COLUMNS:
                if name not in columns:
                    raise ConfigError(
                        f"{where}, line {lineno}: missing column '{name}'; the column line "
                        f"must name {', '.join(REQUIRED_COLUMNS)} (and optionally cm)"
                    )
            continue
        fields = [f.strip() for f in line.split(",")]
        if len(fields) != len(columns):
            raise ConfigError(
                f"{where}, line {lineno}: {len(fields)} values but {len(columns)} columns "
                f"({','.join(columns)})"
            )
        values = []
        for name, f in zip(columns, fields, strict=True):
            try:
                v = float(f)
            except ValueError:
                raise ConfigError(
                    f"{where}, line {lineno}: column '{name}' value {f!r} is not a number"
                ) from None
            if not math.isfinite(v):
                raise ConfigError(
                    f"{where}, line {lineno}: column '{name}' value {f!r} is not finite"
                )
            values.append(v)
        rows.append(values)
        row_lines.append(lineno)

    for key in REQUIRED_HEADERS:
        if key not in metadata or not metadata[key]:
            raise ConfigError(
                f"{where}, line 1: missing required header '# {key}: ...' "
                f"(required headers: {', '.join(REQUIRED_HEADERS)})"
            )
    try:
        reynolds = float(metadata["reynolds"])
    except ValueError:
        reynolds = float("nan")
    if not (math.isfinite(reynolds) and reynolds > 0.0):
        raise ConfigError(
            f"{where}, line {header_line['reynolds']}: header reynolds "
            f"{metadata['reynolds']!r} must be a positive number"
        )
    if columns is None:
        raise ConfigError(f"{where}, line 1: no column line 'alpha_deg,cl,cd' found")
    if len(rows) < MIN_ROWS:
        last = row_lines[-1] if row_lines else column_lineno
        raise ConfigError(
            f"{where}, line {last}: {len(rows)} data rows, at least {MIN_ROWS} are required"
        )

    data = np.array(rows, dtype=float)
    col = {name: data[:, k] for k, name in enumerate(columns)}
    alpha = col["alpha_deg"]
    for k in range(len(rows)):
        lineno = row_lines[k]
        if not -180.0 <= alpha[k] <= 180.0:
            raise ConfigError(f"{where}, line {lineno}: alpha_deg {alpha[k]:g} outside [-180, 180]")
        if k > 0 and alpha[k] <= alpha[k - 1]:
            what = "duplicated" if alpha[k] == alpha[k - 1] else "not increasing"
            raise ConfigError(
                f"{where}, line {lineno}: alpha_deg {alpha[k]:g} {what} (previous row "
                f"{alpha[k - 1]:g}); alpha must be strictly increasing"
            )
        if col["cd"][k] <= 0.0:
            raise ConfigError(f"{where}, line {lineno}: cd {col['cd'][k]:g} must be > 0")
    return PolarTable(
        alpha_deg=alpha.copy(),
        cl=col["cl"].copy(),
        cd=col["cd"].copy(),
        cm=col["cm"].copy() if "cm" in col else None,
        reynolds=reynolds,
        source=metadata["source"],
        metadata=metadata,
    )


def read_polar_csv(path: str | Path) -> PolarTable:
    """Read and parse the CSV polar file at ``path`` (ConfigError if missing or malformed)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{p}: polar file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{p}: cannot read polar file ({exc})") from None
    return parse_polar_csv(text, p)


def format_polar_csv(
    alpha_deg,
    cl,
    cd,
    metadata: dict[str, object],
    cm=None,
) -> str:
    """Format a polar as CSV text; ``metadata`` must hold 'reynolds' and 'source'.

    Values with newlines are rejected (ConfigError) since a header is one line.
    """
    for key in REQUIRED_HEADERS:
        if key not in metadata:
            raise ConfigError(f"metadata: required key '{key}' missing")
    lines = []
    for key, value in metadata.items():
        text = str(value)
        if "\n" in text or "\r" in text or ":" in str(key):
            raise ConfigError(f"metadata['{key}']: keys must not contain ':', values no newline")
        lines.append(f"# {key}: {text}")
    cols = [np.asarray(alpha_deg, float), np.asarray(cl, float), np.asarray(cd, float)]
    names = ["alpha_deg", "cl", "cd"]
    if cm is not None:
        cols.append(np.asarray(cm, float))
        names.append("cm")
    lines.append(",".join(names))
    for row in zip(*cols, strict=True):
        lines.append(",".join(f"{v:.6g}" if k == 0 else f"{v:.8f}" for k, v in enumerate(row)))
    return "\n".join(lines) + "\n"


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (temporary file in the same folder + os.replace)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
        os.replace(tmp, p)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return p
