"""ductuav report on the notional test table (no coupled solves): files and numbers."""

import sys
from pathlib import Path

import matplotlib.image as mpimg
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from test_dynamics import notional_table_path  # noqa: E402

from ductuav.references import reference  # noqa: E402
from ductuav.report import build_report, table_5_1  # noqa: E402
from ductuav.tables import load_table  # noqa: E402
from ductuav.vehicle import load_vehicle  # noqa: E402


def test_table_5_1_rows_match_the_rotor_model():
    rows = table_5_1(load_vehicle())
    no_loss, loss = rows
    assert 4.47 <= no_loss["ours"] <= 5.5
    assert loss["ours"] < no_loss["ours"]
    assert no_loss["thesis"] == reference("bet_thrust_6000_rpm_no_tip_loss").value
    assert loss["thesis"] == reference("bet_thrust_6000_rpm_tip_loss").value
    assert loss["thesis"] / no_loss["thesis"] - 1 == pytest.approx(-0.077, abs=5e-4)


def test_report_writes_pngs_and_summary(tmp_path):
    table = load_table(notional_table_path(tmp_path))
    summary = build_report(tmp_path / "rep", table=table, flow=False)
    text = summary.read_text()
    for name in ("table_5_1.png", "hover_lift_vs_rpm.png", "lift_drag_vs_speed.png",
                 "disk_fields_10p7ms.png"):
        img = mpimg.imread(tmp_path / "rep" / name)
        assert img.shape[0] > 200 and img.shape[1] > 300
        assert name in text
    assert "Table 5-1" in text and f"{reference('hover_lift_6000_rpm').value:.4g}" in text
    with pytest.raises(FileNotFoundError):
        mpimg.imread(tmp_path / "rep" / "flow_slices_hover.png")


def _md_tables(text: str) -> list[list[dict[str, str]]]:
    """The pipe tables of a markdown text as rows of {header: cell} (GFM: ``\\|`` is a
    literal bar); a row with the wrong number of cells fails."""
    import re
    tables, block = [], []
    for line in [*text.splitlines(), ""]:
        if line.startswith("|"):
            block.append([c.strip().replace("\\|", "|")
                          for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]])
            continue
        if block:
            head, rule, *rows = block
            assert all(set(c) <= set("-:") for c in rule) and len(rule) == len(head)
            for r in rows:
                assert len(r) == len(head), (head, r)
            tables.append([dict(zip(head, r, strict=True)) for r in rows])
            block = []
    return tables


def test_summary_tables_parse_back_to_their_numbers(tmp_path):
    """A '|' in a cell (the airfoil cases are keyed '4412|6.1') no longer shifts the columns:
    every table parses back with its header's width and the numbers it was given."""
    from ductuav.viz.report import write_markdown_summary
    rows = [{"case": "4412|6.1", "lift_N": 12.3456, "GOE 527 blend lift_N": None},
            {"case": "4412|10.7", "lift_N": 9.87, "GOE 527 blend lift_N": 10.5}]
    path = write_markdown_summary(tmp_path / "s.md", [("Airfoil", rows), ("Note", "text")])
    (table,) = _md_tables(path.read_text())
    assert [r["case"] for r in table] == ["4412|6.1", "4412|10.7"]
    assert float(table[0]["lift_N"]) == pytest.approx(12.35, abs=5e-3)
    assert table[0]["GOE 527 blend lift_N"] == "n/a"
    assert float(table[1]["GOE 527 blend lift_N"]) == pytest.approx(10.5, abs=1e-9)


def test_report_summary_tables_hold_the_report_numbers(tmp_path):
    table = load_table(notional_table_path(tmp_path))
    summary = build_report(tmp_path / "rep", table=table, flow=False)
    t51, hover, *rest = _md_tables(summary.read_text())
    ours = {r["label"]: float(r["ours"]) for r in t51}
    rows = table_5_1(load_vehicle())
    for r in rows:
        assert ours[r["label"]] == pytest.approx(r["ours"], rel=1e-3)
    assert [float(r["experiment_N"]) for r in hover] == [
        reference(f"hover_lift_{rpm}_rpm").value for rpm in (6000, 10000)]
    for r in hover:
        assert float(r["error"]) == pytest.approx(float(r["ours_N"]) / float(r["experiment_N"])
                                                  - 1, abs=1e-3)
