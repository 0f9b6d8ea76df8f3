"""Command line: robots, show, urdf, fk, reproduce (robot-model section)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin

import rpf
from rpf.cli import main
from rpf.cli._robots import robots_markdown

DOCS = Path(__file__).resolve().parent.parent / "docs"


def test_cli_robots_lists_every_robot(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    for name in rpf.list_robots():
        assert name in out
    assert "puma" in out and "fanuc" in out


def test_cli_robots_markdown_matches_docs(capsys):
    """docs/robots.md is generated: regenerate with `rpf robots --markdown`."""
    assert (DOCS / "robots.md").read_text(encoding="utf-8") == robots_markdown()


def test_cli_show_prints_dh_in_mm_deg(capsys):
    assert main(["show", "abb_irb1400"]) == 0
    out = capsys.readouterr().out
    assert "data: inertials no (dynamics), motors no" in out
    assert (
        "475.000" in out and "-90.000" in out and "K = (-1, +1, +1, -1, +1, +1)" in out
    )


def test_cli_fk_home_json(capsys):
    assert (
        main(["fk", "abb_irb1400", "--q-deg", "0", "0", "0", "0", "0", "0", "--json"])
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(data["xyz_mm"], [955.0, 0.0, 1195.0], atol=1e-9)


def test_cli_urdf_writes_loadable_file(tmp_path, capsys):
    out = tmp_path / "irb.urdf"
    assert main(["urdf", "abb_irb1400", "-o", str(out)]) == 0
    model = pin.buildModelFromUrdf(str(out))
    assert model.nq == 6


def test_cli_errors_are_clear(capsys):
    assert main(["show", "abb_irb14"]) == 1
    assert "did you mean" in capsys.readouterr().err
    assert main(["fk", "abb_irb1400", "--q-deg", "0", "0"]) == 1
    assert "needs 6 values" in capsys.readouterr().err
    assert main(["nonsense"]) == 2  # usage error: one line, no traceback
    err = capsys.readouterr().err
    assert err.startswith("rpf: error: argument COMMAND: invalid choice: 'nonsense'")
    assert err.count("\n") == 1


def test_reproduce_robot_models_section(tmp_path, capsys):
    assert (
        main(["reproduce", "--out", str(tmp_path), "--quick", "--only", "robot_models"])
        == 0
    )
    text = (tmp_path / "report.md").read_text()
    assert "## Robot models" in text and "Table 2.9 point 6" in text
    assert "missing from the library" not in text
    pngs = list((tmp_path / "figures").glob("robot_*_home.png"))
    assert len(pngs) == 6
    html = (tmp_path / "report.html").read_text()
    every_png = list((tmp_path / "figures").glob("*.png"))  # also thesis Figure 2.4
    assert html.count("data:image/png;base64,") == len(every_png) >= len(pngs)
