"""data/references.toml: every reference value with its unit and where it comes from."""

import math

import pytest

from ductuav.errors import ConfigError
from ductuav.references import PATH, reference, references


def test_every_reference_names_unit_kind_and_place():
    refs = references()
    assert len(refs) >= 6
    for r in refs.values():
        assert r.unit == "N" and r.where and r.note and r.value > 0
        assert r.cite.startswith("Halwick 2012") and r.where in r.cite
    # the measured hover lift rises with RPM as RPM^1.86 (momentum theory, ideal: 2)
    n = math.log(reference("hover_lift_10000_rpm").value
                 / reference("hover_lift_6000_rpm").value) / math.log(10000 / 6000)
    assert n == pytest.approx(1.86, abs=0.01)


def test_unknown_names_and_keys_are_named_errors(tmp_path):
    with pytest.raises(ConfigError, match="no reference 'lift'.*hover_lift_6000_rpm"):
        reference("lift")
    bad = tmp_path / "refs.toml"
    bad.write_text(PATH.read_text().replace('unit = "N"', 'unit = "N"\npage = 61', 1))
    with pytest.raises(ConfigError,
                       match=r"refs.toml: unknown key\(s\) 'hover_lift_6000_rpm.page'"):
        references(bad)
