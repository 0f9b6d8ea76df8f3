"""``rpf studio``: the robot-modelling workbench of the thesis as a local web app.

Layer 5, beside ``cli`` and ``report``; the library never imports it. The state logic
(`StudioState`, no GUI) is importable without viser; the web app (`Studio`, `serve`)
imports viser and yourdfpy on first use. See ``docs/studio.md``.
"""

from __future__ import annotations

from rpf.studio.ik import Branch, branch_label
from rpf.studio.state import DEFAULT_ROBOT, StudioState


def __getattr__(name: str):
    if name in ("Studio", "serve"):
        from rpf.studio import app

        return getattr(app, name)
    raise AttributeError(f"module 'rpf.studio' has no attribute {name!r}")


__all__ = ["DEFAULT_ROBOT", "Branch", "Studio", "StudioState", "branch_label", "serve"]
