"""Every example script runs headless (MPLBACKEND=Agg) and exits 0."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parent.parent / "examples").glob("*.py"))
EXAMPLE_TIMEOUT_S = 120


def test_examples_exist():
    assert len(EXAMPLES) >= 3, "examples/ should hold at least three scripts"


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs_headless(script, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    cwd, out_dir = tmp_path / "cwd", tmp_path / "out"
    cwd.mkdir()
    out = subprocess.run(
        [sys.executable, str(script), str(out_dir)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=EXAMPLE_TIMEOUT_S,
    )
    assert out.returncode == 0, f"{script.name} failed:\n{out.stdout}\n{out.stderr}"
    # outputs go to the given folder (or a temporary one), never the current folder
    assert not any(cwd.iterdir()), f"{script.name} wrote {sorted(cwd.iterdir())}"
    if "sys.argv" in script.read_text(encoding="utf-8"):
        assert any(out_dir.iterdir()), f"{script.name} ignored its output folder"


def test_examples_readme_lists_every_script():
    readme = (EXAMPLES[0].parent / "README.md").read_text(encoding="utf-8")
    missing = [p.name for p in EXAMPLES if f"`{p.name}`" not in readme]
    assert not missing, f"examples/README.md does not index {missing}"
