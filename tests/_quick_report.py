"""One quick report per test session, shared by the report tests (HTML, provenance).

Only fast sections are built (about 6 s in all): robot_models (robot provenance texts,
figures), inverse_kinematics and dynamics (wide tables: the rigid-body B matrix is
wider than 1000 px) and planar_redundant (more figures). motors_control (about 30 s
in quick mode) is left out; its ">= 10 dB" prose is covered by a unit test of the
Markdown clean-up. A section broken by unrelated work is written into the report as
failed; the page is still checked.
"""

from __future__ import annotations

from pathlib import Path

REPORT_SECTIONS = ("robot_models", "inverse_kinematics", "dynamics", "planar_redundant")
"""The sections of the shared quick report."""

_CACHE: dict[str, Path] = {}


def quick_report(tmp_path_factory) -> Path:
    """The folder of the session's quick report (built on first use)."""
    if "dir" not in _CACHE:
        from rpf.report import ReportSectionError, reproduce

        out = tmp_path_factory.mktemp("quick_report")
        try:
            reproduce(out, quick=True, only=list(REPORT_SECTIONS))
        except ReportSectionError:
            pass  # failures are in the report; these tests check the page itself
        _CACHE["dir"] = out
    return _CACHE["dir"]
