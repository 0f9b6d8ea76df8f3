"""Robot files: loading, saving, and clear errors for malformed files."""

from __future__ import annotations

import numpy as np
import pytest

import rpf
from rpf import RobotFileError, UnknownRobotError
from rpf.formats.toml_read import load_file, robot_from_dict

ATOL_POS_M = 1e-12
ATOL_REL = 1e-12

GOOD = """
name = "Test arm"
source = "unit test"
[[joint]]
a_mm = 100.0
d_mm = 400.0
alpha_deg = -90.0
lim_deg = [-170, 170]
[[joint]]
a_mm = 500.0
d_mm = 0.0
alpha_deg = 0.0
offset_deg = -90.0
lim_deg = [-90, 90]
"""


def _write(tmp_path, text, name="arm.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_load_file_good_converts_units(tmp_path):
    robot = load_file(_write(tmp_path, GOOD))
    assert robot.n == 2
    assert robot.d[0] == 0.4  # 400 / 1000 exactly, not 400 * 1e-3
    np.testing.assert_allclose(robot.alpha, [-np.pi / 2, 0.0])
    np.testing.assert_allclose(robot.theta_offset, [0.0, -np.pi / 2])


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("a_mm = 500.0", "a_cm = 500.0", r"key 'a_cm' in \[\[joint\]\] 2.*a_m, a_mm"),
        ("alpha_deg = 0.0", "alpah_deg = 0.0", r"'alpah_deg'.*did you mean alpha_deg"),
        ("d_mm = 0.0\n", "", r"'d_m or d_mm' in \[\[joint\]\] 2.*present"),
        ("lim_deg = [-90, 90]", "lim_deg = [90, -90]", r"lower < upper"),
        (
            "lim_deg = [-90, 90]",
            "lim_deg = [-90]",
            r"lim_deg.*list of 2 finite numbers",
        ),
        ("a_mm = 500.0", 'a_mm = "five"', r"a_mm.*finite number, got 'five'"),
        ("a_mm = 500.0", "a_mm = nan", r"a_mm.*finite number"),
        ('source = "unit test"', "", r"key 'source'.*non-empty string"),
        ('source = "unit test"', 'source = "x"\ncolour = "red"', r"'colour'"),
        ('source = "unit test"', 'source = "x"\nbrand = 5', r"key 'brand'.*a string"),
        ('source = "unit test"', 'source = "x"\nverified = 1', r"'verified'.*true or"),
    ],
)
def test_load_file_malformed_names_file_key_and_form(tmp_path, old, new, message):
    text = GOOD.replace(old, new)
    path = _write(tmp_path, text)
    with pytest.raises(RobotFileError, match=message) as info:
        load_file(path)
    assert str(path) in str(info.value)


def test_load_file_bad_inertial_and_sign(tmp_path):
    text = GOOD.replace("lim_deg = [-90, 90]", "lim_deg = [-90, 90]\nsign = 3")
    with pytest.raises(RobotFileError, match=r"'sign'.*-1 or 1"):
        load_file(_write(tmp_path, text))
    inertial = (
        "\n[joint.inertial]\nmass_kg = -2.0\ncom_m = [0, 0, 0]\n"
        "inertia_kg_m2 = [1, 1, 1, 0, 0, 0]\n"
    )
    text = GOOD + inertial.replace("-2.0", "2.0")
    with pytest.raises(RobotFileError, match="every joint or in none"):
        load_file(_write(tmp_path, text))
    text = GOOD.replace("lim_deg = [-170, 170]", "lim_deg = [-170, 170]" + inertial)
    text = text + inertial.replace("-2.0", "2.0")
    with pytest.raises(RobotFileError, match=r"'mass_kg'.*mass must be >= 0"):
        load_file(_write(tmp_path, text))


def test_load_file_not_toml(tmp_path):
    with pytest.raises(RobotFileError, match="not valid TOML"):
        load_file(_write(tmp_path, "name = ["))


def test_load_robot_unknown_name_suggests_close_names():
    with pytest.raises(UnknownRobotError, match=r"did you mean .*abb_irb1400"):
        rpf.load_robot("abb_irb140O")
    with pytest.raises(UnknownRobotError, match="does not exist"):
        rpf.load_robot("no/such/file.toml")


@pytest.mark.parametrize("name", rpf.list_robots())
def test_save_load_roundtrip_every_library_robot(name, tmp_path, rng):
    robot = rpf.load_robot(name)
    path = rpf.save(robot, tmp_path / f"{name}.toml")
    again = load_file(path)
    assert again.name == robot.name and again.source == robot.source
    assert again.verified == robot.verified and again.n == robot.n
    for field in (
        "a",
        "d",
        "alpha",
        "theta_offset",
        "joint_sign",
        "lower",
        "upper",
        "velocity_limit",
        "effort_limit",
        "base",
        "tool",
    ):
        np.testing.assert_allclose(
            getattr(again, field),
            getattr(robot, field),
            rtol=ATOL_REL,
            atol=ATOL_POS_M,
            err_msg=field,
        )
    Q = rng.uniform(robot.lower, robot.upper, (5, robot.n))
    np.testing.assert_allclose(again.fk(Q), robot.fk(Q), atol=ATOL_POS_M)
    for key, (x, y) in {
        "inertials": (robot.inertials, again.inertials),
        "motors": (robot.motors, again.motors),
    }.items():
        assert (x is None) == (y is None), key
    if robot.inertials is not None:
        for b1, b2 in zip(robot.inertials, again.inertials, strict=True):
            np.testing.assert_allclose(
                b2.inertia, b1.inertia, rtol=ATOL_REL, atol=1e-15
            )
            np.testing.assert_allclose(b2.com, b1.com, rtol=ATOL_REL, atol=1e-15)
            assert b2.mass == pytest.approx(b1.mass, rel=ATOL_REL)
    if robot.coupling is not None:
        np.testing.assert_array_equal(again.coupling, robot.coupling)
    assert dict(again.configurations).keys() == dict(robot.configurations).keys()


def test_robot_from_dict_opw_form():
    data = {
        "name": "opw",
        "source": "test",
        "opw": {
            "a1_mm": 100,
            "a2_mm": -135,
            "b_mm": 0,
            "c1_mm": 615,
            "c2_mm": 705,
            "c3_mm": 755,
            "c4_mm": 85,
            "offsets_deg": [0, 0, -90, 0, 0, 0],
        },
        "joint": [{"lim_deg": [-180, 180]}] * 6,
    }
    robot = robot_from_dict(data)
    assert robot.K == (-1, 1, -1, 1, -1, 1)
    data["joint"] = [{"lim_deg": [-180, 180], "a_mm": 3}] * 6
    with pytest.raises(RobotFileError, match="'a_mm'"):
        robot_from_dict(data)
