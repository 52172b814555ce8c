"""Vehicle file: the bundled D1A loads; bad values name the file, the key and the range."""

import re

import numpy as np
import pytest

from ductuav.errors import ConfigError
from ductuav.vehicle import default_vehicle_path, load_rotor_file, load_vehicle


@pytest.fixture(scope="module")
def text():
    return default_vehicle_path().read_text()


def write(tmp_path, text, name="v.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_bundled_d1a_matches_the_thesis_geometry():
    v = load_vehicle()
    assert v.rotor.radius == pytest.approx(0.119)          # D = 23.8 cm
    assert v.rotor.blades == 3
    assert v.rotor.chord[-1] == pytest.approx(0.0127, abs=1e-4)       # ~1.3 cm [0.5 in] tip
    assert np.degrees(v.rotor.pitch[-1]) == pytest.approx(14.0, abs=0.05)  # ~14 deg tip pitch
    gap = v.duct.inner_radius / v.rotor.radius - 1
    assert gap == pytest.approx(0.02, abs=0.002)           # ~2 % tip gap
    assert [f.spin for f in v.fans] == [1, -1]             # counter-rotating
    assert len(v.sha256) == 64


def test_notional_mass_hovers_at_65_to_75_percent_of_max_rpm():
    """Measured hover lift (thesis Fig. 3-4, data/references.toml) at 6000 and 10,000 RPM."""
    from ductuav.references import reference
    l6, l10 = (reference(f"hover_lift_{rpm}_rpm").value for rpm in (6000, 10000))
    v = load_vehicle()
    n = np.log(l10 / l6) / np.log(10000 / 6000)
    rpm_hover = 6000 * (v.mass.mass * 9.80665 / l6) ** (1 / n)
    assert 0.65 <= rpm_hover / v.motor.rpm_max <= 0.75


@pytest.mark.parametrize("old,new,pattern", [
    ("radius = 0.119", "radius = -0.119", r"'rotor.radius' = -0.119 is outside the allowed"),
    ("0.01905, 0.02007", "0.0, 0.02007", r"'rotor.chord\[0\]' = 0 is outside the allowed"),
    ("blades = 3", "blades = 3\nfoo = 1", r"unknown key\(s\) 'rotor.foo'"),
    ("blades = 3", "blades = 3.5", r"'rotor.blades' must be an integer"),
    ('rotation = "cw"', 'rotation = "left"', r"'fan\[0\].rotation' = 'left' is not one of"),
    ("tilt_deg = 0.0\n\n[[fan]]", "tilt_deg = 12.0\n\n[[fan]]",
     r"'fan\[0\].tilt_deg' = 12 is outside the allowed range \[-10, 10\]"),
    ("inner_radius = 0.1214", "inner_radius = 0.110", r"'duct.inner_radius' = 0.11"),
    ("position = [0.22, 0.0, 0.0]", "position = [0.05, 0.0, 0.0]", r"overlap"),
    ('polar = "d1a_blended"', 'polar = "nope"', r"'rotor.polar'"),
    ("0.0254, 0.03175", "0.0354, 0.03175", r"'rotor.r' must be strictly increasing"),
])
def test_bad_values_name_file_key_and_range(tmp_path, text, old, new, pattern):
    assert old in text
    p = write(tmp_path, text.replace(old, new, 1))
    with pytest.raises(ConfigError) as exc:
        load_vehicle(p)
    msg = str(exc.value)
    assert str(p) in msg
    assert re.search(pattern, msg), msg


def test_syntax_error_and_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_vehicle(write(tmp_path, "name = \n"))
    with pytest.raises(ConfigError, match="file not found"):
        load_vehicle(tmp_path / "missing.toml")


def test_rotor_file_has_the_vehicle_rotor_schema(tmp_path, text):
    rotor_table = text[text.index("[rotor]"):text.index("[duct]")]
    rotor_table = rotor_table.replace('polar = "d1a_blended"', 'polar = "d1a_blended"')
    p = write(tmp_path, rotor_table, "rotor.toml")
    r = load_rotor_file(p)
    assert r.radius == pytest.approx(0.119)
    with pytest.raises(ConfigError, match="unknown key 'duct'"):
        load_rotor_file(write(tmp_path, rotor_table + "\n[duct]\nchord = 1\n", "bad.toml"))


def test_station_rescaling_keys(tmp_path):
    """chord_scale multiplies the chord stations, pitch_offset_deg adds to the pitch; bad
    values name the key and the range."""
    import tomllib

    src = default_vehicle_path().read_text()
    raw = tomllib.loads(src)
    base = load_vehicle()
    scale, off = raw["rotor"]["chord_scale"], raw["rotor"]["pitch_offset_deg"]
    np.testing.assert_allclose(base.rotor.chord, np.array(raw["rotor"]["chord"]) * scale)
    np.testing.assert_allclose(np.degrees(base.rotor.pitch),
                               np.array(raw["rotor"]["pitch_deg"]) + off)
    bad = src.replace(f"chord_scale = {scale}", "chord_scale = 0.0")
    p = tmp_path / "v.toml"
    p.write_text(bad)
    with pytest.raises(ConfigError, match=r"chord_scale.*allowed range"):
        load_vehicle(p)

