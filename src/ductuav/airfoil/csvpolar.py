"""Read and write the ductuav CSV polar format.

Format (one file = one airfoil at one or several Reynolds numbers)::

    # reynolds: 70000
    # source: XFOIL, Halwick 2012 sec. 2.2.3
    # n_crit: 9                      <- any further `key: value` header is kept as metadata
    alpha_deg,cl,cd                  <- column line; `alpha_deg,cl,cd,cm` is also accepted
    -20.0,-0.41,0.21
    ...

A polar over several Reynolds numbers adds a ``reynolds`` column and lists one block of rows
per Reynolds number, blocks in increasing Re::

    # reynolds: 70000                <- the reference Re: used where no local Re is known
    # source: NeuralFoil ...
    reynolds,alpha_deg,cl,cd,cm
    30000,-20,-0.37,0.21,-0.02
    ...                               <- block Re = 30000, alpha increasing
    60000,-20,...                     <- next block

* Header lines start with ``#`` and hold ``key: value`` metadata (keys are lower-cased and
  stripped; values are kept as strings). ``reynolds`` (a positive number) and ``source`` are
  required; a ``#`` line without a colon is a plain comment. Blank lines are ignored.
* The first line that is neither blank nor ``#`` is the column line: the names ``alpha_deg``,
  ``cl``, ``cd`` (required), ``cm`` and ``reynolds`` (optional), each once, in any order.
* Each following line is one row with exactly one value per column: finite numbers, alpha in
  degrees, strictly increasing within a block (no duplicates), within [-180, 180]; ``cd > 0``;
  at least 5 rows per block.
* With a ``reynolds`` column: positive values, at least 2 distinct, rows grouped by Re in
  strictly increasing order (a new block starts where the value changes); the ``reynolds``
  header (the reference Re) must lie within the column's range.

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
OPTIONAL_COLUMNS = ("cm", "reynolds")
REQUIRED_HEADERS = ("reynolds", "source")
MIN_ROWS = 5


@dataclass(frozen=True)
class PolarTable:
    """Tabulated polar at one Reynolds number (alpha in degrees, un-extended)."""

    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray | None
    reynolds: float
    source: str
    metadata: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class PolarFile:
    """A parsed polar file: one :class:`PolarTable` per Reynolds number (increasing Re).

    ``reynolds`` is the reference Re of the ``# reynolds`` header; ``multi_re`` is True when
    the file has a ``reynolds`` column (then ``blocks`` holds 2 or more tables).
    """

    blocks: tuple[PolarTable, ...]
    reynolds: float
    source: str
    metadata: dict[str, str]
    multi_re: bool


@dataclass
class _Lines:
    """The raw content of a polar file: headers, the column line and numeric rows."""

    metadata: dict[str, str] = field(default_factory=dict)
    header_line: dict[str, int] = field(default_factory=dict)
    columns: list[str] | None = None
    column_lineno: int = 0
    rows: list[list[float]] = field(default_factory=list)
    row_lines: list[int] = field(default_factory=list)


def parse_polar_csv(text: str, path: str | Path = "<string>") -> PolarFile:
    """Parse CSV polar ``text`` (see module docstring); ``path`` is used in error messages.

    Raises ConfigError("<path>, line <n>: ...") on any malformed header, column line or row.
    """
    where = str(path)
    lines = _Lines()
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            _read_header(lines, line, raw, lineno, where)
        elif lines.columns is None:
            lines.columns = _read_columns(line, lineno, where)
            lines.column_lineno = lineno
        else:
            lines.rows.append(_read_row(line, lines.columns, lineno, where))
            lines.row_lines.append(lineno)
    reynolds = _check_headers(lines, where)
    if lines.columns is None:
        raise ConfigError(f"{where}, line 1: no column line 'alpha_deg,cl,cd' found")
    if not lines.rows:
        raise ConfigError(f"{where}, line {lines.column_lineno}: 0 data rows, at least "
                          f"{MIN_ROWS} are required")
    data = np.array(lines.rows, dtype=float)
    col = {name: data[:, k] for k, name in enumerate(lines.columns)}
    spans = _block_spans(col.get("reynolds"), lines.row_lines, where)
    blocks = tuple(_block_table(col, lines, a, b, reynolds, where) for a, b in spans)
    multi = "reynolds" in col
    if multi:
        lo, hi = blocks[0].reynolds, blocks[-1].reynolds
        if not lo <= reynolds <= hi:
            raise ConfigError(
                f"{where}, line {lines.header_line['reynolds']}: header reynolds {reynolds:g} "
                f"(the reference Re) outside the reynolds column's range [{lo:g}, {hi:g}]")
    return PolarFile(blocks, reynolds, lines.metadata["source"], lines.metadata, multi)


def _read_header(lines: _Lines, line: str, raw: str, lineno: int, where: str) -> None:
    body = line[1:].strip()
    if ":" not in body:
        return  # free comment
    key, _, value = body.partition(":")
    key = key.strip().lower()
    if not key:
        raise ConfigError(f"{where}, line {lineno}: empty header key in {raw!r}")
    if key in lines.metadata:
        raise ConfigError(f"{where}, line {lineno}: header '{key}' repeated "
                          f"(first on line {lines.header_line[key]})")
    lines.metadata[key] = value.strip()
    lines.header_line[key] = lineno


def _read_columns(line: str, lineno: int, where: str) -> list[str]:
    columns = [c.strip().lower() for c in line.split(",")]
    allowed = REQUIRED_COLUMNS + OPTIONAL_COLUMNS
    for name in columns:
        if name not in allowed:
            raise ConfigError(f"{where}, line {lineno}: unknown column '{name}'; "
                              f"allowed columns are {', '.join(allowed)}")
    for name in set(columns):
        if columns.count(name) > 1:
            raise ConfigError(f"{where}, line {lineno}: column '{name}' repeated")
    for name in REQUIRED_COLUMNS:
        if name not in columns:
            raise ConfigError(
                f"{where}, line {lineno}: missing column '{name}'; the column line "
                f"must name {', '.join(REQUIRED_COLUMNS)} (and optionally cm, reynolds)")
    return columns


def _read_row(line: str, columns: list[str], lineno: int, where: str) -> list[float]:
    fields = [f.strip() for f in line.split(",")]
    if len(fields) != len(columns):
        raise ConfigError(f"{where}, line {lineno}: {len(fields)} values but {len(columns)} "
                          f"columns ({','.join(columns)})")
    values = []
    for name, f in zip(columns, fields, strict=True):
        try:
            v = float(f)
        except ValueError:
            raise ConfigError(
                f"{where}, line {lineno}: column '{name}' value {f!r} is not a number"
            ) from None
        if not math.isfinite(v):
            raise ConfigError(f"{where}, line {lineno}: column '{name}' value {f!r} is not finite")
        values.append(v)
    return values


def _check_headers(lines: _Lines, where: str) -> float:
    """The required headers are present; returns the header Reynolds number."""
    for key in REQUIRED_HEADERS:
        if key not in lines.metadata or not lines.metadata[key]:
            raise ConfigError(
                f"{where}, line 1: missing required header '# {key}: ...' "
                f"(required headers: {', '.join(REQUIRED_HEADERS)})")
    text = lines.metadata["reynolds"]
    try:
        reynolds = float(text)
    except ValueError:
        reynolds = float("nan")
    if not (math.isfinite(reynolds) and reynolds > 0.0):
        raise ConfigError(f"{where}, line {lines.header_line['reynolds']}: header reynolds "
                          f"{text!r} must be a positive number")
    return reynolds


def _block_spans(re_col, row_lines: list[int], where: str) -> list[tuple[int, int]]:
    """Row ranges [a, b) of equal Reynolds number (one range without a reynolds column)."""
    n = len(row_lines)
    if re_col is None:
        return [(0, n)]
    for k in range(n):
        if re_col[k] <= 0.0:
            raise ConfigError(f"{where}, line {row_lines[k]}: reynolds {re_col[k]:g} must be > 0")
        if k > 0 and re_col[k] < re_col[k - 1]:
            raise ConfigError(
                f"{where}, line {row_lines[k]}: reynolds {re_col[k]:g} after {re_col[k - 1]:g}; "
                "rows must be grouped by Reynolds number in increasing order")
    starts = [0] + [k for k in range(1, n) if re_col[k] != re_col[k - 1]]
    if len(starts) < 2:
        raise ConfigError(
            f"{where}, line {row_lines[0]}: the reynolds column holds one value "
            f"({re_col[0]:g}); a one-Re polar names it in the '# reynolds' header only")
    return list(zip(starts, starts[1:] + [n], strict=True))


def _block_table(col, lines: _Lines, a: int, b: int, header_re: float, where: str):
    """Check the rows [a, b) of one Reynolds number and return them as a PolarTable."""
    row_lines = lines.row_lines
    if b - a < MIN_ROWS:
        raise ConfigError(
            f"{where}, line {row_lines[b - 1]}: {b - a} data rows, at least {MIN_ROWS} are "
            "required" + (f" per Reynolds number ({col['reynolds'][a]:g})"
                          if "reynolds" in col else ""))
    alpha, cd = col["alpha_deg"], col["cd"]
    for k in range(a, b):
        lineno = row_lines[k]
        if not -180.0 <= alpha[k] <= 180.0:
            raise ConfigError(f"{where}, line {lineno}: alpha_deg {alpha[k]:g} outside [-180, 180]")
        if k > a and alpha[k] <= alpha[k - 1]:
            what = "duplicated" if alpha[k] == alpha[k - 1] else "not increasing"
            raise ConfigError(
                f"{where}, line {lineno}: alpha_deg {alpha[k]:g} {what} (previous row "
                f"{alpha[k - 1]:g}); alpha must be strictly increasing")
        if cd[k] <= 0.0:
            raise ConfigError(f"{where}, line {lineno}: cd {cd[k]:g} must be > 0")
    reynolds = float(col["reynolds"][a]) if "reynolds" in col else header_re
    return PolarTable(
        alpha_deg=alpha[a:b].copy(), cl=col["cl"][a:b].copy(), cd=cd[a:b].copy(),
        cm=col["cm"][a:b].copy() if "cm" in col else None, reynolds=reynolds,
        source=lines.metadata["source"], metadata=lines.metadata)


def read_polar_csv(path: str | Path) -> PolarFile:
    """Read and parse the CSV polar file at ``path`` (ConfigError if missing or malformed)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{p}: polar file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{p}: cannot read polar file ({exc})") from None
    return parse_polar_csv(text, p)


def format_polar_csv(alpha_deg, cl, cd, metadata: dict[str, object], cm=None,
                     reynolds=None) -> str:
    """Format a polar as CSV text; ``metadata`` must hold 'reynolds' and 'source'.

    ``reynolds`` (one value per row, optional) writes the multi-Re ``reynolds`` column; rows
    must then be grouped by Re (the reader checks). Values with newlines are rejected
    (ConfigError) since a header is one line.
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
    fmt = ["{:.6g}"] + ["{:.8f}"] * (len(cols) - 1)
    if reynolds is not None:
        cols.insert(0, np.asarray(reynolds, float))
        names.insert(0, "reynolds")
        fmt.insert(0, "{:.0f}")
    lines.append(",".join(names))
    for row in zip(*cols, strict=True):
        lines.append(",".join(f.format(v) for f, v in zip(fmt, row, strict=True)))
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
