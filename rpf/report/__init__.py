"""The reproduction report of ``rpf reproduce`` (layer 5).

Each module in ``rpf/report/sections/`` defines ``ORDER`` (int), ``TITLE`` (str) and
``build(ctx) -> Section``; they are discovered and run in ``ORDER``. A section returns
Markdown text (tables produced by the code, never typed in), the figures it saved
through ``ctx.save_figure`` and its errata. The report is written as ``report.md`` and
as a self-contained ``report.html`` (figures embedded, a table of contents, ids on
every heading), with a closing errata list.

Progress: with ``progress=True`` :func:`reproduce` prints one line on stderr as each
section starts and one with its time when it ends; a section wraps its long loops in
``ctx.progress(iterable, desc=...)``, which shows a tqdm bar on stderr for a loop that
runs longer than :data:`PROGRESS_DELAY_S` (and nothing when progress is off).
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rpf.report._html import protect_markdown, to_html

PROGRESS_DELAY_S: float = 3.0
"""A loop wrapped in ``ctx.progress`` shows its bar only after running this long [s]:
short steps stay quiet, steps "longer than a few seconds" get a bar."""
FIGURE_DPI: int = 100
"""Resolution of the report figures [dots per inch]; with the palette compression of
:meth:`ReportContext.save_figure` the full report stays well under 5 MB."""
FIGURE_COLOURS: int = 256
"""Palette size of the compressed report PNGs (plots use few colours; 256 keeps
anti-aliased lines and colour maps visually unchanged)."""


class ReportInputError(ValueError):
    """A bad argument of :func:`reproduce` (section name, output folder)."""


class ReportSectionError(RuntimeError):
    """One or more sections raised; the report was written with their tracebacks."""


@dataclass(frozen=True)
class Erratum:
    """One error found in the thesis or the paper."""

    where: str  # e.g. "thesis Appendix A, J11"
    printed: str  # what the thesis or the paper prints
    correct: str  # what rpf implements, with the evidence
    # "error", "deliberate simplification" or "probable text-extraction artefact"
    kind: str = "error"


@dataclass(frozen=True)
class Section:
    """One section of the report."""

    title: str
    markdown: str
    figures: tuple[str, ...] = ()
    errata: tuple[Erratum, ...] = ()


@dataclass
class ReportContext:
    """What a section gets: where to write, a figure saver and a progress wrapper."""

    out_dir: Path
    quick: bool = False  # fewer samples, for tests
    figures: list[str] = field(default_factory=list)
    show_progress: bool = False  # progress bars on stderr (``rpf reproduce`` sets it)

    def progress(self, iterable, desc: str | None = None, total: int | None = None):
        """Wrap a long loop: ``for x in ctx.progress(items, desc="simulating"):``.

        Yields the items of ``iterable`` unchanged. When progress is on, a tqdm bar on
        stderr appears once the loop has run :data:`PROGRESS_DELAY_S` seconds and is
        cleared when it ends; otherwise the iterable is returned as it is.
        """
        if not self.show_progress:
            return iterable
        from tqdm import tqdm

        return tqdm(
            iterable,
            desc=desc,
            total=total,
            file=sys.stderr,
            delay=PROGRESS_DELAY_S,
            leave=False,
            dynamic_ncols=True,
        )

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
        path = self.out_dir / rel
        fig.savefig(path, dpi=FIGURE_DPI, bbox_inches="tight")
        import matplotlib.pyplot as plt

        plt.close(fig)
        _compress_png(path)
        self.figures.append(rel)
        return rel


def _compress_png(path: Path) -> None:
    """Re-save a PNG with a :data:`FIGURE_COLOURS` palette (3-4x smaller)."""
    from PIL import Image

    with Image.open(path) as im:
        rgb = im.convert("RGB")
    small = rgb.quantize(colors=FIGURE_COLOURS, method=Image.Quantize.MEDIANCUT)
    small.save(path, optimize=True)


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
    headers = ["section", "where", "kind", "printed in the source", "correct (rpf)"]
    return md_table(headers, rows)


def section_names() -> list[str]:
    """The module names of the report sections, in report order (for ``--only``)."""
    return [m.__name__.rsplit(".", 1)[-1] for m in discover_sections()]


def _check_only(only) -> None:
    if not only:
        return
    valid = section_names()
    bad = [s for s in only if s not in valid]
    if bad:
        raise ReportInputError(
            f"unknown report section {', '.join(map(repr, bad))}; "
            f"valid sections: {', '.join(valid)}"
        )


def prepare_out_dir(out_dir) -> Path:
    """Create ``out_dir`` and check it is a writable folder, before any long work.

    Raises :class:`ReportInputError` naming the folder when it is an existing file,
    cannot be created, or cannot be written (or when ``report.md``/``report.html``
    in it cannot be replaced).
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ReportInputError(
            f"output folder '{out}' is an existing file; give a folder path"
        )
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ReportInputError(
            f"output folder '{out}' is not writable ({reason})"
        ) from None
    for name in ("report.md", "report.html", "figures"):
        p = out / name
        bad = (p.is_dir() if name != "figures" else p.exists() and not p.is_dir())
        if bad or (p.exists() and not os.access(p, os.W_OK)):
            raise ReportInputError(f"'{p}' exists and cannot be replaced")
    return out


def _say(enabled: bool, text: str) -> None:
    if enabled:
        print(text, file=sys.stderr, flush=True)


def reproduce(
    out_dir="report",
    *,
    quick: bool = False,
    only: list[str] | None = None,
    progress: bool = False,
):
    """Regenerate every table and figure of the thesis and the paper into ``out_dir``.

    Returns the path of ``report.md``; ``report.html`` is written beside it. ``only``
    names section modules (see :func:`section_names`); an unknown name or an output
    folder that cannot be written raises :class:`ReportInputError` before any work.
    ``progress=True`` prints a line per section on stderr as it starts and ends (with
    its time) and lets sections show progress bars (``ctx.progress``). A section that
    raises is reported as failed in the report and makes this function raise
    :class:`ReportSectionError` (a ``RuntimeError``) after the report is written.
    """
    _check_only(only)
    out = prepare_out_dir(out_dir)
    import matplotlib

    matplotlib.use("Agg")
    ctx = ReportContext(out, quick=quick, show_progress=progress)
    parts = [
        "# rpf reproduction report\n",
        "Every number and figure below is computed by rpf when this report is "
        "generated (`rpf reproduce`). Sources: Djuric 2007 (thesis) and Yahya et "
        "al. 2012 (planar redundant arm).\n",
    ]
    errata: list[tuple[str, Erratum]] = []
    failures = []
    mods = [m for m in discover_sections()
            if not only or m.__name__.rsplit(".", 1)[-1] in only]
    t_all = time.perf_counter()
    for k, mod in enumerate(mods, start=1):
        tag = f"[{k}/{len(mods)}] {mod.TITLE}"
        _say(progress, f"{tag} ...")
        t0 = time.perf_counter()
        status = "done"
        try:
            sec = mod.build(ctx)
        except Exception:  # report the failure, keep the other sections
            failures.append(mod.TITLE)
            status = "FAILED"
            sec = Section(
                mod.TITLE,
                "**This section failed:**\n\n```\n" + traceback.format_exc() + "```\n",
            )
        dt = time.perf_counter() - t0
        _say(progress, f"{tag}: {status} in {dt:.1f} s")
        parts.append(
            f"## {sec.title}\n\n{sec.markdown}\n\n*(section computed in {dt:.1f} s)*\n"
        )
        errata += [(sec.title, e) for e in sec.errata]
    parts.append("## Errata of the thesis and the paper\n\n" + _errata_markdown(errata))
    text = protect_markdown("\n".join(parts))
    md_path = out / "report.md"
    md_path.write_text(text, encoding="utf-8")
    html_path = out / "report.html"
    html_path.write_text(
        to_html(text, out, "rpf reproduction report"), encoding="utf-8"
    )
    _say(progress, f"report written in {time.perf_counter() - t_all:.1f} s")
    if failures:
        raise ReportSectionError(
            f"report sections failed: {', '.join(failures)} (see {md_path})"
        )
    return md_path


__all__ = [
    "Erratum",
    "ReportContext",
    "ReportInputError",
    "ReportSectionError",
    "Section",
    "md_table",
    "reproduce",
    "section_names",
]
