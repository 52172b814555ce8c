"""ductuav report on the notional test table (no coupled solves): files and numbers."""

import sys
from pathlib import Path

import matplotlib.image as mpimg
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from test_dynamics import notional_table_path  # noqa: E402

from ductuav.report import build_report, table_5_1  # noqa: E402
from ductuav.tables import load_table  # noqa: E402
from ductuav.vehicle import load_vehicle  # noqa: E402


def test_table_5_1_rows_match_the_rotor_model():
    rows = table_5_1(load_vehicle())
    no_loss, loss = rows
    assert 4.47 <= no_loss["ours"] <= 5.5
    assert loss["ours"] < no_loss["ours"]
    assert no_loss["thesis"] == 5.46 and loss["thesis"] == 5.04


def test_report_writes_pngs_and_summary(tmp_path):
    table = load_table(notional_table_path(tmp_path))
    summary = build_report(tmp_path / "rep", table=table, flow=False)
    text = summary.read_text()
    for name in ("table_5_1.png", "hover_lift_vs_rpm.png", "lift_drag_vs_speed.png",
                 "disk_fields_10p7ms.png"):
        img = mpimg.imread(tmp_path / "rep" / name)
        assert img.shape[0] > 200 and img.shape[1] > 300
        assert name in text
    assert "Table 5-1" in text and "13.75" in text
    with pytest.raises(FileNotFoundError):
        mpimg.imread(tmp_path / "rep" / "flow_slices_hover.png")
