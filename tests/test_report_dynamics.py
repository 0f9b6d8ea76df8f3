"""Dynamics report section: verdicts follow their stated tolerances and models."""

from __future__ import annotations

import pytest

from rpf.report.sections import dynamics as sec

ERRATUM_KINDS = {"error", "deliberate simplification",
                 "probable text-extraction artefact"}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    import matplotlib

    matplotlib.use("Agg")
    from rpf.report import ReportContext

    return sec.build(ReportContext(tmp_path_factory.mktemp("dyn"), quick=True))


def _rows(md: str) -> list[list[str]]:
    start = md.index("| where | element | compared with |")
    lines = md[start:].splitlines()[2:]
    rows = []
    for ln in lines:
        if not ln.startswith("| "):
            break
        rows.append([c.strip() for c in ln.strip().strip("|").split(" | ")])
    return rows


def test_eq149_is_judged_against_the_thesis_model(built):
    rows = {(r[0], r[2]): r for r in _rows(built.markdown)}
    own = rows[("Eq. 149 vs Eq. 145", sec.MODEL_THESIS)]
    assert own[8] == "erratum"
    assert "gives -6.86e-05 kg m^2" in own[9] and "coefficient is -4e-05" in own[9]
    other = rows[("Eq. 149", sec.MODEL_THESIS_ARMSTRONG6)]
    assert other[8] != "reproduced" and "other model" in other[8]


def test_appendix_g_is_never_reproduced_by_another_model(built):
    for r in _rows(built.markdown):
        if r[2] == sec.MODEL_APPENDIX_G and r[8].startswith("consistent"):
            rel = float(r[6])
            assert rel <= 0.15  # the stated tolerance of the comparison
        if r[2] == sec.MODEL_APPENDIX_G and r[8] == "reproduced":
            assert r[9].startswith("reproduced:")  # exact structural property
    assert "compares it with a different model of the same robot" in built.markdown


def test_eq153_is_a_deliberate_simplification(built):
    rows = {r[0]: r for r in _rows(built.markdown)}
    assert rows["Eq. 153 (= 0)"][8] == "deliberate simplification"
    kinds = {e.where: e.kind for e in built.errata}
    assert kinds["thesis Eq. 153 (= 0), a16"] == "deliberate simplification"
    assert (kinds["thesis Eqs. 150-151, leading factor"]
            == "probable text-extraction artefact")
    assert all(k in ERRATUM_KINDS for k in kinds.values())
