"""Thesis and measured reference values, from one data file (``data/references.toml``).

Each value carries its unit, its kind (measured or thesis model), where in the source it is
(figure, table, section) and a note; the report, ``scripts/validate_coupled.py`` and the tests
read them from here, so each number is typed in once::

    from ductuav.references import reference
    reference("hover_lift_6000_rpm").value          # 13.75 [N]
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from .config import Section, load_toml
from .errors import ConfigError

PATH = Path(__file__).parent / "data" / "references.toml"
SCHEMA = "ductuav.references/1"
SOURCE = "Halwick 2012 (MS thesis, Penn State)"


@dataclass(frozen=True)
class Reference:
    name: str
    value: float
    unit: str
    kind: str
    where: str
    note: str

    @property
    def cite(self) -> str:
        """e.g. 'Halwick 2012 (MS thesis, Penn State), Fig. 3-4, sec. 5.3.2'."""
        return f"{SOURCE}, {self.where}"


@cache
def references(path: Path = PATH) -> dict[str, Reference]:
    """All reference values of the file, by name (validated: unknown keys are errors)."""
    root = Section(load_toml(path), path)
    root.schema(SCHEMA, required=True)
    out = {}
    for name in [k for k in root.data if k != "schema"]:
        s = root.section(name)
        out[name] = Reference(name, s.float("value", -math.inf, math.inf), s.str("unit"),
                              s.str("kind", ("measured", "thesis model")), s.str("where"),
                              s.str("note"))
        s.done()
    root.done()
    return out


def reference(name: str) -> Reference:
    """One reference value; a ConfigError naming the file and the known names otherwise."""
    refs = references()
    if name not in refs:
        raise ConfigError(f"{PATH}: no reference {name!r} (have: {', '.join(refs)})")
    return refs[name]
