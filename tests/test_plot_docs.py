"""docs/plot.md: its examples run, their images are committed and small, and the page
lists every plot function (issue 13)."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

import rpf.plot

DOCS = Path(__file__).resolve().parent.parent / "docs"
MAX_IMAGE_BYTES = 150_000
"""A docs image must stay small (read on GitHub and shipped in the sdist) [bytes]."""


def _tool():
    spec = importlib.util.spec_from_file_location("make_plot_images",
                                                  DOCS / "make_plot_images.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


TOOL = _tool()
EXAMPLES = TOOL.examples()


def test_page_has_examples_with_images():
    assert len(EXAMPLES) >= 3
    page = (DOCS / "plot.md").read_text(encoding="utf-8")
    for name, _ in EXAMPLES:
        assert f"](images/{name}.png)" in page, name
        img = DOCS / "images" / f"{name}.png"
        assert img.is_file(), f"run python docs/make_plot_images.py ({img} missing)"
        assert img.stat().st_size <= MAX_IMAGE_BYTES
    assert (DOCS / "README.md").read_text(encoding="utf-8").count("(plot.md)") == 1


@pytest.mark.parametrize(("name", "code"), EXAMPLES, ids=[n for n, _ in EXAMPLES])
def test_example_runs_and_draws(name, code, tmp_path):
    path = TOOL.run_example(name, code, tmp_path)
    assert path.stat().st_size > 5_000  # something was drawn
    assert path.stat().st_size <= MAX_IMAGE_BYTES


def test_page_lists_every_plot_function():
    page = (DOCS / "plot.md").read_text(encoding="utf-8")
    table = page.split("## Everything else", 1)[1]
    listed = set(re.findall(r"`(plot_\w+)`", table))
    assert listed == set(dir(rpf.plot)), (
        f"missing: {sorted(set(dir(rpf.plot)) - listed)}, "
        f"unknown: {sorted(listed - set(dir(rpf.plot)))}"
    )
