"""The reproduction report of ``rpf reproduce`` (layer 5).

Each module in ``rpf/report/sections/`` defines ``ORDER`` (int), ``TITLE`` (str) and
``build(ctx) -> Section``; they are discovered and run in ``ORDER``. A section returns
Markdown text (tables produced by the code, never typed in), the figures it saved
through ``ctx.save_figure`` and its errata. The report is written as ``report.md`` and
as a self-contained ``report.html`` (figures embedded), with a closing errata list.
"""

from __future__ import annotations

import base64
import importlib
import pkgutil
import re
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Erratum:
    """One error found in a seed document."""

    where: str  # e.g. "thesis Appendix A, J11"
    printed: str  # what the seed says
    correct: str  # what rpf implements, with the evidence
    kind: str = "error"  # or "deliberate simplification", "text-extraction artefact"


@dataclass(frozen=True)
class Section:
    """One section of the report."""

    title: str
    markdown: str
    figures: tuple[str, ...] = ()
    errata: tuple[Erratum, ...] = ()


@dataclass
class ReportContext:
    """What a section gets: where to write, and a figure saver."""

    out_dir: Path
    quick: bool = False  # fewer samples, for tests
    figures: list[str] = field(default_factory=list)

    def __post_init__(self):
        self.out_dir = Path(self.out_dir)

    @property
    def fig_dir(self) -> Path:
        d = self.out_dir / "figures"
        d.mkdir(parents=True, exist_ok=True)
        return d

    def save_figure(self, fig, name: str) -> str:
        """Save a figure as ``figures/<name>.png``; returns the relative path."""
        _ = self.fig_dir  # creates the folder
        rel = f"figures/{name}.png"
        fig.savefig(self.out_dir / rel, dpi=110, bbox_inches="tight")
        import matplotlib.pyplot as plt

        plt.close(fig)
        self.figures.append(rel)
        return rel


def md_table(headers, rows, fmt: str = "{:.6g}") -> str:
    """A Markdown table; floats are formatted with ``fmt``, pipes are escaped."""

    def cell(x):
        if isinstance(x, float | np.floating):
            text = "NaN" if np.isnan(x) else fmt.format(float(x))
        else:
            text = str(x)
        return text.replace("|", "\\|")

    lines = [
        "| " + " | ".join(cell(h) for h in headers) + " |",
        "|" + "---|" * len(headers),
    ]
    lines += ["| " + " | ".join(cell(c) for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def discover_sections() -> list:
    """The section modules, sorted by ``ORDER``."""
    from rpf.report import sections

    mods = [
        importlib.import_module(f"{sections.__name__}.{m.name}")
        for m in pkgutil.iter_modules(sections.__path__)
        if not m.name.startswith("_")
    ]
    return sorted(mods, key=lambda m: m.ORDER)


def _errata_markdown(errata: list[tuple[str, Erratum]]) -> str:
    if not errata:
        return "No errata were recorded.\n"
    rows = [[sec, e.where, e.kind, e.printed, e.correct] for sec, e in errata]
    headers = ["section", "where", "kind", "printed in the seed", "correct (rpf)"]
    return md_table(headers, rows)


def _html(markdown_text: str, out_dir: Path) -> str:
    import markdown

    body = markdown.markdown(markdown_text, extensions=["tables", "fenced_code"])

    def embed(match):
        path = out_dir / match.group(1)
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        return f'src="data:image/png;base64,{data}"'

    body = re.sub(r'src="(figures/[^"]+\.png)"', embed, body)
    style = (
        "body{font-family:sans-serif;max-width:70em;margin:auto;padding:1em}"
        "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;"
        "padding:2px 6px;font-size:90%}img{max-width:100%}"
    )
    return (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>rpf reproduction "
        f"report</title><style>{style}</style></head><body>{body}</body></html>\n"
    )


def reproduce(out_dir="report", *, quick: bool = False, only: list[str] | None = None):
    """Regenerate every table and figure of both seeds into ``out_dir``.

    Returns the path of ``report.md``; ``report.html`` is written beside it. A section
    that raises is reported as failed in the report and makes this function raise
    ``RuntimeError`` after the report is written.
    """
    import matplotlib

    matplotlib.use("Agg")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ctx = ReportContext(out, quick=quick)
    parts = [
        "# rpf reproduction report\n",
        "Every number and figure below is computed by rpf when this report is "
        "generated (`rpf reproduce`). Sources: Djuric 2007 (thesis) and Yahya et "
        "al. 2012 (planar redundant arm).\n",
    ]
    errata: list[tuple[str, Erratum]] = []
    failures = []
    for mod in discover_sections():
        if only and mod.__name__.rsplit(".", 1)[-1] not in only:
            continue
        t0 = time.perf_counter()
        try:
            sec = mod.build(ctx)
        except Exception:  # report the failure, keep the other sections
            failures.append(mod.TITLE)
            sec = Section(
                mod.TITLE,
                "**This section failed:**\n\n```\n" + traceback.format_exc() + "```\n",
            )
        dt = time.perf_counter() - t0
        parts.append(
            f"## {sec.title}\n\n{sec.markdown}\n\n*(section computed in {dt:.1f} s)*\n"
        )
        errata += [(sec.title, e) for e in sec.errata]
    parts.append("## Errata of the seeds\n\n" + _errata_markdown(errata))
    text = "\n".join(parts)
    md_path = out / "report.md"
    md_path.write_text(text, encoding="utf-8")
    (out / "report.html").write_text(_html(text, out), encoding="utf-8")
    if failures:
        raise RuntimeError(
            f"report sections failed: {', '.join(failures)} (see {md_path})"
        )
    return md_path


__all__ = ["Erratum", "ReportContext", "Section", "md_table", "reproduce"]
