"""`rpf reproduce`: progress lines and bars on stderr, `-q`, and input checks that run
before the long work (issue 13 progress; issue 10 class 9)."""

from __future__ import annotations

import io
import re
import types

import pytest

import rpf.report as report
from rpf.cli import main
from rpf.report import ReportContext, ReportInputError, discover_sections

FAST_SECTIONS = ("inverse_kinematics", "dynamics")
"""Two real sections that build in about a second each in quick mode."""
USER_ERROR_EXIT = 1
"""Exit status of a user error (CLI convention of issue 10)."""


def _titles(names):
    mods = {m.__name__.rsplit(".", 1)[-1]: m for m in discover_sections()}
    return [mods[n].TITLE for n in names]


def test_progress_line_per_section_start_and_end(tmp_path, capsys):
    rc = main(["reproduce", "-o", str(tmp_path), "--quick", "--only", *FAST_SECTIONS])
    out, err = capsys.readouterr()
    # a section broken by unrelated work still gets its lines (status FAILED, exit 1)
    assert rc in (0, 1), err
    assert (tmp_path / "report.html").is_file()
    n = len(FAST_SECTIONS)
    for k, title in enumerate(_titles(FAST_SECTIONS), start=1):
        assert f"[{k}/{n}] {title} ..." in err, err
        assert re.search(
            rf"\[{k}/{n}\] {re.escape(title)}: (done|FAILED) in \d+\.\d s", err
        ), err
    assert re.search(r"report written in \d+\.\d s", err)
    assert "Traceback" not in err


def _fake_section(order, title, fail=False):
    def build(ctx):
        if fail:
            raise ZeroDivisionError("boom")
        return report.Section(title, f"Text of {title}.\n")

    return types.SimpleNamespace(
        __name__=f"rpf.report.sections.fake{order}", ORDER=order, TITLE=title,
        build=build,
    )


def test_every_section_gets_lines_even_a_failing_one(tmp_path, capsys, monkeypatch):
    fakes = [_fake_section(1, "First"), _fake_section(2, "Second", fail=True),
             _fake_section(3, "Third")]
    monkeypatch.setattr(report, "discover_sections", lambda: fakes)
    rc = main(["reproduce", "-o", str(tmp_path)])
    out, err = capsys.readouterr()
    assert rc == 1 and out == ""
    lines = err.strip().splitlines()
    assert lines[:6] == [
        "[1/3] First ...", lines[1], "[2/3] Second ...", lines[3], "[3/3] Third ...",
        lines[5],
    ]
    assert re.fullmatch(r"\[1/3\] First: done in \d+\.\d s", lines[1])
    assert re.fullmatch(r"\[2/3\] Second: FAILED in \d+\.\d s", lines[3])
    assert re.fullmatch(r"\[3/3\] Third: done in \d+\.\d s", lines[5])
    assert lines[-1] == (
        f"rpf reproduce: error: report sections failed: Second "
        f"(see {tmp_path / 'report.md'})"
    )
    assert "ZeroDivisionError: boom" in (tmp_path / "report.md").read_text()


def test_quiet_silences_progress(tmp_path, capsys, monkeypatch):
    fakes = [_fake_section(1, "First"), _fake_section(2, "Second")]
    monkeypatch.setattr(report, "discover_sections", lambda: fakes)
    monkeypatch.setattr(report, "PROGRESS_DELAY_S", 0.0)
    rc = main(["reproduce", "--out", str(tmp_path), "-q"])
    out, err = capsys.readouterr()
    assert rc == 0 and err == ""
    assert "First" in (tmp_path / "report.html").read_text()


def test_ctx_progress_shows_a_bar_for_a_long_loop(tmp_path, monkeypatch):
    fake_err = io.StringIO()
    monkeypatch.setattr("sys.stderr", fake_err)
    monkeypatch.setattr(report, "PROGRESS_DELAY_S", 0.0)
    ctx = ReportContext(tmp_path, show_progress=True)
    assert list(ctx.progress(range(5), desc="sampling")) == [0, 1, 2, 3, 4]
    text = fake_err.getvalue()
    assert "sampling:" in text and "/5 [" in text  # a tqdm bar with its total


def test_ctx_progress_is_transparent_when_off(tmp_path, capsys):
    items = [1, 2, 3]
    ctx = ReportContext(tmp_path)
    assert ctx.progress(items, desc="x") is items
    assert capsys.readouterr().err == ""


def test_ctx_progress_quiet_for_short_loops(tmp_path, capsys):
    ctx = ReportContext(tmp_path, show_progress=True)
    assert sum(ctx.progress(range(100), desc="short")) == 4950
    assert "short" not in capsys.readouterr().err  # under PROGRESS_DELAY_S: no bar


def _assert_user_error(rc, err, *needles):
    assert rc == USER_ERROR_EXIT
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("rpf reproduce: error: ")
    for needle in needles:
        assert needle in lines[0]


def test_only_unknown_section_lists_the_valid_names(tmp_path, capsys):
    rc = main(["reproduce", "-o", str(tmp_path / "r"), "--only", "bogus_section"])
    _, err = capsys.readouterr()
    _assert_user_error(rc, err, "'bogus_section'", *report.section_names())
    assert not (tmp_path / "r").exists()  # checked before anything is written


def test_out_under_sys_is_rejected_before_work(capsys):
    rc = main(["reproduce", "--out", "/sys/rpf_report_test", "--quick"])
    _, err = capsys.readouterr()
    _assert_user_error(rc, err, "/sys/rpf_report_test")


def test_out_an_existing_file_is_rejected(tmp_path, capsys):
    f = tmp_path / "a_file"
    f.write_text("keep me")
    rc = main(["reproduce", "--out", str(f), "--quick", "--only", "dynamics"])
    _, err = capsys.readouterr()
    _assert_user_error(rc, err, str(f))
    assert re.search("file", err.split(str(f))[1])  # says why: it is a file
    assert f.read_text() == "keep me"


def test_out_with_unreplaceable_report_file(tmp_path, capsys):
    (tmp_path / "report.html").mkdir()
    rc = main(["reproduce", "--out", str(tmp_path), "--quick", "--only", "dynamics"])
    _, err = capsys.readouterr()
    _assert_user_error(rc, err, "report.html", "cannot be replaced")


def test_library_out_checks_name_the_reason(tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    with pytest.raises(ReportInputError, match="is an existing file"):
        report.prepare_out_dir(f)
    with pytest.raises(ReportInputError, match="not writable"):
        report.prepare_out_dir("/sys/rpf_report_test")
    assert report.prepare_out_dir(tmp_path / "new" / "deep").is_dir()


def test_library_reproduce_raises_before_work(tmp_path):
    with pytest.raises(ReportInputError, match="valid sections: robot_models"):
        report.reproduce(tmp_path, only=["robot_model"])
    assert not any(tmp_path.iterdir())
    assert issubclass(ReportInputError, ValueError)
