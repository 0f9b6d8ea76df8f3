"""Provenance is public: no internal names in robot files, docs, code, CLI output, URDF
comments or the generated report (issue 13). Readers must be able to look a source up,
so texts cite the thesis/paper table, the ROS-Industrial package and file, ARTE, the
Robotics Toolbox model file, never the project's own notes or folders."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import rpf
from rpf.cli import main
from tests._quick_report import quick_report

REPO = Path(__file__).resolve().parent.parent

FORBIDDEN: dict[str, str] = {
    "reference notes": r"reference[ _-]notes",
    "project corpora": r"\bcorp(ora|us)\b",
    "shared folder": r"(\.\./|\b)shared/",
    "notes file industrial_robots.md": r"industrial_robots\.md",
    "notes file robots_from_seeds.md": r"robots_from_seeds",
    "peer_cases folder": r"\bpeer_cases/",
    "seeds folder or 'the seeds' (the thesis and the paper)": (
        r"\bseeds/|\bboth seeds\b|\b(errata|tables?|figures?) of the seeds\b"
    ),
    "seed documents": r"\bseed documents?\b",
}
"""Internal names a reader cannot look up, by what they are (value: regex, any case)."""
_PATTERN = re.compile("|".join(f"(?:{p})" for p in FORBIDDEN.values()), re.IGNORECASE)

DOC_FILES = sorted(
    [*REPO.glob("docs/*.md"), REPO / "README.md", *REPO.glob("examples/*.md")]
)
ROBOT_FILES = sorted(REPO.glob("robots/*.toml"))
CODE_SUFFIXES = (".py", ".xml", ".urdf", ".toml", ".txt", ".md", ".sh", ".yaml")
CODE_FILES = sorted(
    p for top in ("rpf", "bench", "examples", ".ci", "urdf_templates")
    for p in (REPO / top).rglob("*")
    if p.is_file() and (p.suffix in CODE_SUFFIXES or top == ".ci")
    and "__pycache__" not in p.parts
)


def _hits(text: str, where: str) -> list[str]:
    """``where:line: text`` for each line of ``text`` that holds a forbidden name."""
    out = []
    for k, line in enumerate(text.splitlines(), start=1):
        m = _PATTERN.search(line)
        if m:
            lo = max(0, m.start() - 40)
            out.append(f"{where}:{k}: ...{line[lo:m.end() + 40]}...")
    return out


def _assert_clean(hits: list[str]) -> None:
    assert not hits, "internal names found:\n" + "\n".join(hits[:40])


def test_the_pattern_catches_each_internal_name():
    samples = [
        "rpf reference notes robots_from_seeds.md section 4.3",
        "the project corpora have none",
        "see shared/reference/x and ../shared",
        "industrial_robots.md section 4.2",
        "the forms of peer_cases/README.md",
        "every table of both seeds",
        "Errata of the seeds",
    ]
    for s in samples:
        assert _hits(s, "x"), s
    for s in ["ROS-Industrial abb_irb2400_support, urdf/irb2400_macro.xacro",
              "Djuric 2007 thesis Table 2.9", "an IK seed (q_seed)", "seeded random",
              "two seeds in one basin", "all but 1 % of the seeds"]:
        assert not _hits(s, "x"), s


def test_robot_files_cite_public_sources_only():
    assert len(ROBOT_FILES) >= 30
    hits = []
    for p in ROBOT_FILES:
        hits += _hits(p.read_text(encoding="utf-8"), p.relative_to(REPO).as_posix())
    _assert_clean(hits)


def test_docs_cite_public_sources_only():
    assert len(DOC_FILES) > 10
    hits = []
    for p in DOC_FILES:
        hits += _hits(p.read_text(encoding="utf-8"), p.relative_to(REPO).as_posix())
    _assert_clean(hits)


def test_code_templates_bench_and_ci_have_no_internal_names():
    hits = []
    assert len(CODE_FILES) > 100
    for p in CODE_FILES:
        hits += _hits(p.read_text(encoding="utf-8"), p.relative_to(REPO).as_posix())
    _assert_clean(hits)


def test_cli_robots_and_show_output(capsys):
    hits = []
    assert main(["robots"]) == 0
    hits += _hits(capsys.readouterr().out, "rpf robots")
    for name in rpf.list_robots():
        assert main(["show", name]) == 0
        hits += _hits(capsys.readouterr().out, f"rpf show {name}")
    _assert_clean(hits)


def test_urdf_comments_cite_public_sources_only():
    hits = []
    for name in rpf.list_robots():
        text = rpf.to_urdf(rpf.load_robot(name))
        hits += _hits(text, f"to_urdf({name})")
    _assert_clean(hits)


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    return quick_report(tmp_path_factory)


def test_generated_report_cites_public_sources_only(report_dir):
    hits = _hits((report_dir / "report.md").read_text(encoding="utf-8"), "report.md")
    html = (report_dir / "report.html").read_text(encoding="utf-8")
    html = re.sub(r"data:image/png;base64,[A-Za-z0-9+/=]+", "", html)
    hits += _hits(html, "report.html")
    _assert_clean(hits)
