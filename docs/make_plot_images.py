"""Run every ``# image: NAME`` code block of docs/plot.md and save its figure.

Usage: ``python docs/make_plot_images.py [OUT_DIR]`` (default ``docs/images``). Each
block runs in a fresh namespace with the Agg backend; the current figure is saved as
``OUT_DIR/NAME.png`` at a small resolution (the page must stay light).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

PAGE = Path(__file__).resolve().parent / "plot.md"
IMAGE_DPI = 70
"""Resolution of the page's PNGs [dots per inch] (each stays under about 100 kB)."""
_BLOCK = re.compile(r"```python\n# image: (\w+)\n(.*?)```", re.DOTALL)


def examples(page: Path = PAGE) -> list[tuple[str, str]]:
    """``(name, code)`` of every image block of the page, in page order."""
    return _BLOCK.findall(page.read_text(encoding="utf-8"))


def run_example(name: str, code: str, out_dir: Path) -> Path:
    """Execute one block and save its current figure as ``out_dir/name.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.close("all")
    exec(compile(code, f"docs/plot.md:{name}", "exec"), {"__name__": f"plot_{name}"})
    path = Path(out_dir) / f"{name}.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    plt.gcf().savefig(path, dpi=IMAGE_DPI, bbox_inches="tight")
    plt.close("all")
    from PIL import Image

    with Image.open(path) as im:  # a 256-colour palette: 2-3x smaller, same look
        small = im.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT)
    small.save(path, optimize=True)
    return path


def main(argv: list[str]) -> int:
    out = Path(argv[0]) if argv else PAGE.parent / "images"
    for name, code in examples():
        print(run_example(name, code, out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
