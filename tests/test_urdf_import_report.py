"""The report section on imported robots, and the shipped copy of the sample."""

from __future__ import annotations

from pathlib import Path

from rpf.refdata import ros_industrial
from rpf.report import ReportContext
from rpf.report.sections import imported_robots

DATA = Path(__file__).resolve().parent / "data" / "ros_industrial"


def test_refdata_copy_equals_test_data():
    ref = ros_industrial()
    assert len(ref["robots"]) == 7
    for entry in ref["robots"]:
        assert entry["urdf"] == (DATA / "urdf" / f"{entry['stem']}.urdf").read_text(
            encoding="utf-8")
        if entry["opw_yaml"] is not None:
            name = entry["opw_file"].split("/")[-1]
            assert entry["opw_yaml"] == (DATA / "opw" / name).read_text(
                encoding="utf-8")
        assert len(entry["commit"]) == 40 and entry["licence"]


def test_imported_robots_section_quick(tmp_path):
    section = imported_robots.build(ReportContext(tmp_path, quick=True))
    text = section.markdown
    assert section.title == imported_robots.TITLE
    assert text.count("RPF, fanuc") == 3 and text.count("RPF, puma") == 3
    assert "not RPF" in text and "numeric: 100%" in text
    assert "q found 100%" in text and "kr16_2" in text
    assert "8fee5e30" in text and "e78bbd15" in text
