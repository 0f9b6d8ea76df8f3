"""Reference data shipped with rpf (layer 0): independent evidence for the report.

``opw_cases()`` is the 2048-case inverse-kinematics suite of the public project
bourumir-wyngs/rs-opw-kinematics (``src/tests/data/cases.yaml``, commit fb51d85,
BSD-3-Clause, see ``LICENSE-rs-opw-kinematics.txt`` beside this file), generated there
with Jmeyer1292/opw_kinematics. rpf converted it from YAML to gzipped JSON without
changing a number; the two OPW parameter sets are from that project's README. Both the
tests and the report's peer-suite table read it from here.
"""

from __future__ import annotations

import functools
import gzip
import json
from pathlib import Path

_HERE = Path(__file__).resolve().parent
OPW_CASES_FILE: Path = _HERE / "opw_cases.json.gz"


@functools.cache
def _opw_cases_text() -> str:
    with gzip.open(OPW_CASES_FILE, "rt", encoding="utf-8") as fh:
        return fh.read()


def opw_cases() -> dict:
    """The peer IK suite: ``{"source", "parameters", "cases": [...]}`` (a fresh copy).

    Each case has ``id``, ``parameters`` (set name), ``joints_deg``,
    ``translation_m``, ``quaternion_xyzw`` (scipy order) and ``solutions_deg`` (8 x 6).

    Examples
    --------
    >>> len(opw_cases()["cases"])
    2048
    """
    return json.loads(_opw_cases_text())


ROS_INDUSTRIAL_FILE: Path = _HERE / "ros_industrial.json.gz"


def ros_industrial() -> dict:
    """Seven ROS-Industrial URDFs and five published OPW YAMLs (a fresh copy).

    From ros-industrial/fanuc (commit 8fee5e30, BSD-3-Clause, ``LICENSE-fanuc.txt``)
    and ros-industrial/kuka_experimental (commit e78bbd15, Apache-2.0,
    ``LICENSE-kuka_experimental.txt``), unchanged: each package's ``ROBOT.xacro``
    expanded with the PyPI xacro package, and its ``config/`` OPW file. Each entry of
    ``"robots"`` has ``stem``, ``repository``, ``commit``, ``package``, ``licence``,
    ``urdf_file``, ``urdf`` (text), ``opw_file`` and ``opw_yaml`` (None without one).
    The report's imported-robots section reads it; the tests use the same files in
    ``tests/data/ros_industrial``.

    Examples
    --------
    >>> len(ros_industrial()["robots"])
    7
    """
    with gzip.open(ROS_INDUSTRIAL_FILE, "rt", encoding="utf-8") as fh:
        return json.load(fh)
