"""Sub-commands that export a robot for other tools: mjcf (MuJoCo), srdf (MoveIt)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from rpf.cli._common import add_robot_argument
from rpf.formats.toml_read import load_robot


def _check_writable(path) -> Path:
    """The output path, after checking that it can be written (ValueError if not)."""
    try:
        from rpf.cli._common import check_writable as shared
    except ImportError:
        shared = None
    if shared is not None:
        shared(path)
        return Path(path)
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise ValueError(f"-o/--out {path} is a folder; give a file name")
    if not parent.is_dir():
        raise ValueError(f"-o/--out {path}: folder {parent} does not exist")
    if not os.access(parent, os.W_OK) or (path.exists()
                                          and not os.access(path, os.W_OK)):
        raise ValueError(f"-o/--out {path} is not writable")
    return path


def _emit(text: str, out, quiet: bool) -> int:
    if out is None:
        sys.stdout.write(text)
        return 0
    Path(out).write_text(text, encoding="utf-8")
    if not quiet:
        print(f"wrote {out}", file=sys.stderr)
    return 0


def _cmd_mjcf(args) -> int:
    from rpf.formats.mjcf import to_mjcf

    out = _check_writable(args.out) if args.out else None
    return _emit(to_mjcf(load_robot(args.robot)), out, args.quiet)


def _cmd_srdf(args) -> int:
    from rpf.formats.srdf import to_srdf

    if args.samples < 1:
        raise ValueError(f"--samples must be a positive integer, got {args.samples}")
    out = _check_writable(args.out) if args.out else None
    text = to_srdf(load_robot(args.robot), samples=args.samples, seed=args.seed)
    return _emit(text, out, args.quiet)


def register(subparsers) -> None:
    from rpf.formats.srdf import SAMPLES, SEED

    p = subparsers.add_parser(
        "mjcf", help="write the MJCF (MuJoCo) model of a robot, with its motors")
    add_robot_argument(p)
    p.add_argument("-o", "--out", metavar="PATH",
                   help="output file (default: standard output)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages")
    p.set_defaults(func=_cmd_mjcf)
    p = subparsers.add_parser(
        "srdf", help="write the SRDF (MoveIt) of a robot's URDF: group, named "
        "configurations, disabled collision pairs")
    add_robot_argument(p)
    p.add_argument("-o", "--out", metavar="PATH",
                   help="output file (default: standard output)")
    p.add_argument("--samples", type=int, default=SAMPLES, metavar="N",
                   help=f"random configurations of the never-colliding search "
                   f"(default {SAMPLES}, MoveIt's)")
    p.add_argument("--seed", type=int, default=SEED, help="seed of those samples")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages")
    p.set_defaults(func=_cmd_srdf)
