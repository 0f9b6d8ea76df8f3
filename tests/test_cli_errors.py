"""Every sub-command: usage and user errors end in one line, never a traceback.

Issue 10 class 9 and the CLI part of issue 13 (gh10, gh13). The sub-commands are
discovered from the parser (``rpf.cli.build_parser``), so a new ``rpf/cli/_<topic>.py``
is covered without an edit here. Each runs in-process through ``rpf.cli.main`` with
``--help``, with no arguments, with one bad value of each argument kind (a number
flag given text, a choice given an unknown value, an unknown robot) and with
unwritable outputs, and must exit with 2 (usage) or 1 (error), one error line on
stderr and no "Traceback". Sub-commands that serve (``set_defaults(serves=True)``
or a ``--port`` flag, e.g. ``rpf studio``) are only given arguments that argparse
itself rejects, so they never start serving. A few runs use the real entry point in
a subprocess (``--version``, a broken pipe).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import signal
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from rpf.cli import build_parser, main
from rpf.cli._common import (
    DIMENSIONLESS_FLAGS,
    FLOAT_TYPES,
    UNIT_SUFFIXES,
    check_writable,
    finite_float,
    positive_float,
    positive_int,
)

CALL_TIMEOUT_S: int = 20
"""Longest a single erroneous call may take: errors come before any long work."""
ROBOT: str = "abb_irb1400"
"""A valid library robot for the positional ROBOT (no load-time warnings)."""
NUMBER_TYPES = (int, float, finite_float, positive_float, positive_int)
"""argparse types for which the text "abc" is certainly a usage error."""
FAST_WITHOUT_ARGUMENTS: tuple[str, ...] = ("robots", "redundant")
"""Sub-commands without required arguments that run quickly with none."""
KEBAB = re.compile(r"^--[a-z][a-z0-9]*(-[a-z0-9]+)*$")
ENTRY = Path(sys.executable).with_name("rpf")


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions
                  if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


SUBCOMMANDS = _subparsers()
NAMES = sorted(SUBCOMMANDS)


def _serves(sp: argparse.ArgumentParser) -> bool:
    return bool(sp.get_default("serves")) or any(
        "--port" in a.option_strings for a in sp._actions)


def _visible_options(sp):
    return [a for a in sp._actions if a.option_strings
            and a.help is not argparse.SUPPRESS
            and not isinstance(a, argparse._HelpAction)]


def _is_output(a: argparse.Action) -> bool:
    """An option naming a file or folder rpf writes."""
    names = " ".join(a.option_strings)
    return bool(a.option_strings) and (
        a.dest in ("out", "output", "meshes", "plot")
        or re.search(r"--(out|output|plot|stl|ply)\b", names) is not None)


def _is_dir_output(a: argparse.Action) -> bool:
    text = f"{a.metavar or ''} {a.help or ''}".lower()
    return "folder" in text or "directory" in text or "DIR" in str(a.metavar)


def _suffix(a: argparse.Action) -> str:
    """A file suffix the option's help or metavar asks for ('' if none)."""
    m = re.search(r"\.([a-z]{2,8})\b", f"{a.metavar or ''} {a.help or ''}")
    return f".{m.group(1)}" if m else ""


def _values(a: argparse.Action) -> list[str]:
    """Plausible valid values for an argument (for the required ones)."""
    if a.dest == "robot":
        return [ROBOT]
    count = a.nargs if isinstance(a.nargs, int) else (
        6 if a.nargs in ("+", "*") else 1)
    if a.choices:
        return [str(next(iter(a.choices)))] * count
    if a.type in NUMBER_TYPES:
        return ["1"] * count
    return ["x"] * count


def _required_argv(sp) -> list[str]:
    argv = []
    for a in sp._actions:
        if not a.option_strings and a.required and a.nargs not in ("?", "*"):
            argv += _values(a)
        elif a.option_strings and a.required:
            argv += [a.option_strings[-1], *_values(a)]
    for group in sp._mutually_exclusive_groups:
        if group.required:
            a = group._group_actions[0]
            argv += [a.option_strings[-1], *_values(a)]
    return argv


def _has_required(sp) -> bool:
    return any(a.required for a in sp._actions) or any(
        g.required for g in sp._mutually_exclusive_groups)


class TooSlow(BaseException):
    """Raised by the alarm; a BaseException so that main cannot report it as a
    user error (TimeoutError is an OSError, which main catches)."""


@contextlib.contextmanager
def _time_limit(argv):
    def stop(signum, frame):
        raise TooSlow(f"rpf {' '.join(argv)} took more than {CALL_TIMEOUT_S} s: "
                      "check the arguments (and outputs) before long work")

    old = signal.signal(signal.SIGALRM, stop)
    signal.alarm(CALL_TIMEOUT_S)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def run(argv, capsys) -> tuple[int, str, str]:
    """(exit status, stdout, stderr) of ``rpf argv`` in-process."""
    capsys.readouterr()
    with _time_limit(argv):
        try:
            status = main(list(argv))
        except SystemExit as exc:
            status = exc.code if isinstance(exc.code, int) else 1
    out, err = capsys.readouterr()
    return status, out, err


def assert_error(argv, capsys, status_expected=(1, 2), match=None) -> str:
    status, _, err = run(argv, capsys)
    assert status in status_expected, (argv, status, err)
    assert "Traceback" not in err, (argv, err)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    errors = [ln for ln in lines if ": error: " in ln]
    assert len(errors) == 1, (argv, err)
    assert all(": warning: " in ln or ": error: " in ln for ln in lines), (argv, err)
    assert errors[0].startswith(f"rpf {argv[0]}: error: "), (argv, err)
    if match is not None:
        assert re.search(match, errors[0]), (argv, errors[0], match)
    return errors[0]


def test_cli_discovers_every_subcommand_module():
    import pkgutil

    import rpf.cli

    modules = [m.name for m in pkgutil.iter_modules(rpf.cli.__path__)
               if m.name.startswith("_") and not m.name.startswith("__")]
    assert len(NAMES) >= len(modules) - 1  # _common adds none
    for expected in ("fk", "ik", "urdf", "workspace", "simulate", "redundant-ik"):
        assert expected in NAMES


@pytest.mark.parametrize("name", NAMES)
def test_cli_help_works_gh10(name, capsys):
    status, out, err = run([name, "--help"], capsys)
    assert status == 0 and "usage: rpf" in out and "Traceback" not in err


RUNS_WITHOUT_ARGUMENTS = frozenset({"reproduce", "studio"})
"""Sub-commands that need no argument and then do long work or serve: the
no-argument call is not made for them (their --help and bad values are)."""


def test_cli_only_known_commands_run_without_arguments_gh10():
    free = {n for n in NAMES if not _has_required(SUBCOMMANDS[n])}
    assert free - set(FAST_WITHOUT_ARGUMENTS) == RUNS_WITHOUT_ARGUMENTS


@pytest.mark.parametrize("name", [n for n in NAMES if n not in RUNS_WITHOUT_ARGUMENTS])
def test_cli_no_arguments_is_a_usage_error_gh10(name, capsys):
    sp = SUBCOMMANDS[name]
    if not _has_required(sp):
        status, out, err = run([name], capsys)
        assert status == 0 and out and "Traceback" not in err
        return
    assert_error([name], capsys, (2,))


@pytest.mark.parametrize("name", NAMES)
def test_cli_bad_value_of_each_kind_gh10(name, capsys):
    sp = SUBCOMMANDS[name]
    base = _required_argv(sp)
    checked = 0
    for a in sp._actions:
        if not a.option_strings or isinstance(a, argparse._HelpAction):
            continue
        n = a.nargs if isinstance(a.nargs, int) else 1
        if a.nargs == 0:
            continue
        if a.choices:
            bad = ["bogus-choice"] * n
        elif a.type in NUMBER_TYPES or _rejects(a.type, "abc"):
            bad = ["abc"] * n
        else:
            continue
        argv = [name, *_without(base, a), a.option_strings[-1], *bad]
        assert_error(argv, capsys, (2,), match=re.escape(a.option_strings[-1]))
        checked += 1
    if not _serves(sp):  # an unknown robot or file must be refused before any work
        for k, a in enumerate(x for x in sp._actions if not x.option_strings):
            if a.nargs in ("?", "*") or a.choices:
                continue
            if a.dest == "robot":
                argv = [name, *_replace_positional(base, sp, k, "no_such_robot_x")]
                assert_error(argv, capsys, (1,), match="no_such_robot_x")
            else:
                missing = "/nonexistent-rpf-dir/no_such_file.urdf"
                argv = [name, *_replace_positional(base, sp, k, missing)]
                assert_error(argv, capsys, (1, 2))
            checked += 1
    if not checked:  # only these take no typed, choice or robot argument at all
        assert name in NO_CHECKABLE_ARGUMENTS, name


NO_CHECKABLE_ARGUMENTS = frozenset({"reproduce", "robots"})
"""Sub-commands without a typed, choice or robot argument to give a bad value."""


def _rejects(kind, text: str) -> bool:
    """True when the argparse type ``kind`` refuses ``text`` (a usage error)."""
    if not callable(kind) or kind is str:
        return False
    try:
        kind(text)
    except (argparse.ArgumentTypeError, ValueError, TypeError):
        return True
    return False


def _without(argv: list[str], action) -> list[str]:
    """``argv`` with the option ``action`` (and its values) removed."""
    out, skip = [], 0
    for tok in argv:
        if skip:
            skip -= 1
            continue
        if tok in action.option_strings:
            skip = action.nargs if isinstance(action.nargs, int) else (
                6 if action.nargs in ("+", "*") else 1)
            continue
        out.append(tok)
    return out


def _replace_positional(argv, sp, k, value):
    argv = list(argv)
    pos = [a for a in sp._actions if not a.option_strings]
    index = sum(len(_values(a)) for a in pos[:k])
    argv[index] = value
    return argv


WRITERS = sorted(n for n in NAMES if not _serves(SUBCOMMANDS[n])
                 and any(_is_output(a) for a in SUBCOMMANDS[n]._actions))
"""Sub-commands with an output-file option (serving ones excluded)."""


def test_cli_every_file_writing_command_is_checked_gh10():
    for name in ("urdf", "workspace", "simulate", "reproduce", "mjcf", "srdf",
                 "import", "reach"):
        assert name in WRITERS, name


@pytest.mark.parametrize("name", WRITERS)
def test_cli_unwritable_outputs_fail_fast_gh10(name, capsys, tmp_path):
    sp = SUBCOMMANDS[name]
    outputs = [a for a in sp._actions if _is_output(a)]
    a_file = tmp_path / "a_file.txt"
    a_file.write_text("x")
    base = _required_argv(sp)
    for a in outputs:
        flag = a.option_strings[-1]
        if _is_dir_output(a):
            bad = ["/sys/rpf-check", str(a_file)]
        else:
            sfx = _suffix(a)
            bad = [f"/sys/rpf-check{sfx}", str(tmp_path),
                   f"/nonexistent-rpf-dir/x{sfx}"]
        for path in bad:
            line = assert_error([name, *_without(base, a), flag, path], capsys, (1, 2))
            assert path in line or "no_such" in line or flag in line, line


# --- the flag convention (issue 13) -----------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_cli_flags_follow_the_convention_gh13(name):
    sp = SUBCOMMANDS[name]
    problems = []
    for a in _visible_options(sp):
        longs = [s for s in a.option_strings if s.startswith("--")]
        shorts = [s for s in a.option_strings if not s.startswith("--")]
        if not longs:
            problems.append(f"{a.option_strings}: no long --flag")
        for s in longs:
            if not KEBAB.match(s):
                problems.append(f"{s}: not kebab-case")
            if a.type in FLOAT_TYPES and s not in DIMENSIONLESS_FLAGS and not any(
                    s.endswith("-" + u) for u in UNIT_SUFFIXES):
                problems.append(f"{s}: takes a quantity but has no unit in its name "
                                f"(one of {', '.join(UNIT_SUFFIXES)})")
            if s == "--output":
                problems.append("--output: an output file is -o/--out")
        if "-o" in shorts and "--out" not in longs:
            problems.append("-o must be -o/--out")
        if "-q" in shorts and "--quiet" not in longs:
            problems.append("-q must be -q/--quiet")
        if isinstance(a.metavar, tuple) and not a.option_strings:
            problems.append(f"{a.dest}: a positional with a tuple metavar")
    for a in sp._actions:
        if not a.option_strings and isinstance(a.metavar, tuple):
            problems.append(f"{a.dest}: positional with a tuple metavar breaks --help")
    assert not problems, f"rpf {name}: " + "; ".join(problems)


def test_cli_robot_is_first_positional_gh13():
    for name, sp in SUBCOMMANDS.items():
        pos = [a for a in sp._actions if not a.option_strings]
        robots = [i for i, a in enumerate(pos) if a.dest == "robot"]
        assert robots in ([], [0]), f"rpf {name}: ROBOT must be the first positional"


# --- specific regressions ---------------------------------------------------------


def test_cli_traceback_on_request(capsys, monkeypatch):
    monkeypatch.setenv("RPF_TRACEBACK", "1")
    with pytest.raises(ValueError, match="no robot named"):
        main(["show", "no_such_robot_x"])


def test_cli_version(capsys):
    import rpf

    status, out, _ = run(["--version"], capsys)
    assert status == 0 and out.strip() == f"rpf {rpf.__version__}"


def test_cli_negative_numbers_are_values_gh10(capsys):
    status, out, err = run(["fk", ROBOT, "--q-deg", "-1e-3", "0", "-.5", "0", "-90",
                            "0", "--json"], capsys)
    assert status == 0, err
    import json

    assert json.loads(out)["q_deg"] == [-1e-3, 0.0, -0.5, 0.0, -90.0, 0.0]
    assert_error(["fk", ROBOT, "--q-deg", "nan", "0", "0", "0", "0", "0"], capsys,
                 (2,), match="not a finite number: 'nan'")


def test_cli_redundant_ik_takes_xyz_mm_gh13(capsys):
    status, out, _ = run(["redundant-ik", "--xyz-mm", "300", "100", "-200"], capsys)
    assert status == 0 and "theta1 [deg]" in out
    assert_error(["redundant-ik", "1", "2"], capsys, (2,))


def test_cli_ik_degenerate_nsa_with_orthonormalize_gh10(capsys):
    assert_error(["ik", ROBOT, "--xyz-mm", "1", "0", "0", "--nsa", *["0"] * 9,
                  "--orthonormalize"], capsys, (1,), match="not a rounded rotation")


def test_cli_ik_marks_solutions_outside_limits_gh13(capsys):
    """IRB 1400, thesis Table 2.10 point 2: q1 = -172.2 deg is beyond +-170 deg."""
    import json

    argv = ["ik", ROBOT, "--xyz-mm", "1072.93", "146.64", "559.44", "--nsa", "-0.32",
            "0.94", "0", "0.94", "0.32", "0", "0", "0", "-1", "--orthonormalize"]
    status, out, _ = run(argv, capsys)
    assert status == 0
    assert "8 of 8 branches exist, 1 within the joint limits" in out
    assert "-172.2175*" in out and "outside limits: q1" in out
    status, out, _ = run([*argv, "--json"], capsys)
    doc = json.loads(out)
    inside = [b["within_limits"] for b in doc["branches"]]
    assert inside == [False, False, True, False, False, False, False, False]
    assert 1 in doc["branches"][0]["outside_limits_joints"]


def test_cli_robots_shows_inertials_and_motors_gh13(capsys):
    import rpf

    status, out, _ = run(["robots"], capsys)
    assert status == 0 and "inertials" in out and "motors" in out
    with warnings.catch_warnings():  # load-time data warnings are not the point here
        warnings.simplefilter("ignore")
        robots = [rpf.load_robot(n) for n in rpf.list_robots()]
    n_in = sum(r.inertials is not None for r in robots)
    n_mo = sum(r.motors is not None for r in robots)
    assert f"{n_in} of {len(robots)} robots have inertials" in out
    assert f"{n_mo} have motors" in out


def test_cli_urdf_output_checks_gh10(capsys, tmp_path):
    assert_error(["urdf", ROBOT, "-o", "/sys/x"], capsys, (1,),
                 match=r"cannot write -o/--out '/sys/x': ")
    assert_error(["urdf", ROBOT, "-o", str(tmp_path)], capsys, (1,),
                 match="it is a folder")
    assert_error(["urdf", ROBOT, "-o", "/nonexistent/x"], capsys, (1,),
                 match="the folder '/nonexistent' does not exist")
    out = tmp_path / "r.urdf"
    assert run(["urdf", ROBOT, "--output", str(out)], capsys)[0] == 0  # old spelling
    assert out.read_text().startswith("<?xml")


def test_cli_workspace_and_simulate_outputs_checked_first_gh10(capsys, tmp_path):
    assert_error(["workspace", ROBOT, "-o", "/sys/x.stl"], capsys, (1,),
                 match="Permission denied|Read-only|not permitted")
    assert_error(["workspace", ROBOT, "--stl", "/sys/x.stl"], capsys, (1,))
    assert_error(["workspace", ROBOT, "-o", str(tmp_path / "x.obj")], capsys, (1,),
                 match="must end in .stl or .ply")
    assert_error(["simulate", "puma560", "--plot", "/sys/x.png"], capsys, (1,),
                 match="cannot write --plot '/sys/x.png'")
    assert_error(["simulate", "puma560", "--duration-s", "1e7"], capsys, (1,),
                 match="MAX_OUTPUT_SAMPLES")


def test_cli_simulate_progress_on_stderr_and_quiet_gh13(capsys):
    argv = ["simulate", "puma560_thesis", "--duration-s", "0.05", "--json"]
    status, out, err = run(argv, capsys)
    assert status == 0 and "simulated" in err and " s" in err
    assert out.lstrip().startswith("{")  # the bar never mixes into stdout
    status, out, err = run([*argv, "-q"], capsys)
    assert status == 0 and "simulated" not in err


def test_cli_workspace_too_fine_step_says_size_gh10(capsys):
    assert_error(["workspace", ROBOT, "--step-deg", "1e-4"], capsys, (1,),
                 match=r"GB of memory\), more than the maximum")


def test_check_writable(tmp_path):
    assert check_writable("-") == Path("-")
    target = tmp_path / "new.txt"
    assert check_writable(target) == target and not target.exists()
    existing = tmp_path / "old.txt"
    existing.write_text("keep")
    check_writable(existing)
    assert existing.read_text() == "keep"
    with pytest.raises(ValueError, match="it is a folder"):
        check_writable(tmp_path)
    with pytest.raises(ValueError, match="the path is empty"):
        check_writable("")
    with pytest.raises(ValueError, match="does not exist"):
        check_writable(tmp_path / "no" / "x.txt")
    assert check_writable(tmp_path / "new_dir" / "sub", directory=True)
    with pytest.raises(ValueError, match="it is a file, not a folder"):
        check_writable(existing, "--out", directory=True)
    with pytest.raises(ValueError, match="cannot write --out '/sys/x'"):
        check_writable("/sys/x", "--out", directory=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.txt"]


# --- the real entry point ---------------------------------------------------------


def _entry() -> list[str]:
    return [str(ENTRY)] if ENTRY.exists() else [sys.executable, "-m", "rpf.cli"]


def test_cli_entry_point_version_and_user_error():
    done = subprocess.run([*_entry(), "--version"], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0 and done.stdout.startswith("rpf ")
    done = subprocess.run([*_entry(), "show", "no_such_robot"], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 1 and done.stderr.count("\n") == 1
    assert done.stderr.startswith("rpf show: error: no robot named")


def test_cli_broken_pipe_exits_quietly_gh10():
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([*_entry(), "robots", "--markdown"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    proc.stdout.close()  # like `| head -0`: every write meets a closed pipe
    _, err = proc.communicate(timeout=60)
    assert "Traceback" not in err.decode() and "BrokenPipe" not in err.decode()
    assert proc.returncode == 0


def test_ik_outside_limits_agrees_with_within_limits(rng):
    """The CLI's per-joint marks and rpf.ik.within_limits select the same rows."""
    import numpy as np

    import rpf
    from rpf.cli._ik import outside_limits

    robot = rpf.load_robot(ROBOT)
    for _ in range(20):
        q = rng.uniform(robot.lower - 1.0, robot.upper + 1.0)
        sol = rpf.ik.solve(robot, robot.fk(q))
        inside = set(rpf.ik.within_limits(robot, sol).branch.tolist())
        marked = {i for i in np.flatnonzero(sol.valid) if not outside_limits(
            robot, sol.q[i])}
        assert marked == inside
