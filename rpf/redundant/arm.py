"""Generator of the three-motor planar arm (Yahya et al. 2012).

A vertical base rotation (joint 1, D-H alpha1 = 90 deg) carries a planar chain of L
links (joints 2..L+1 parallel, offset d between the base axis and the plane). In the
*proposed* design three motors drive it: motor 1 (base rotation, on the fixed base),
motor 2 (shoulder, joint 2, on the rotating base) and motor 3 (on planar link 1, at
joint 3), whose rotation reaches every further joint through ratio-1 gear trains, so
``q3 = q4 = ... = q_{L+1}``. The *conventional* design has one motor per joint, each
riding on the link before the joint it drives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rpf.errors import RobotDefinitionError
from rpf.robot import Inertial, Robot

DESIGNS: tuple[str, ...] = ("proposed", "conventional")
INERTIA_MODELS: tuple[str, ...] = ("paper", "rigid")
PAPER_SOURCE: str = (
    "Yahya, Moghavvemi, Almurib, Sensors 12 (2012) 6869-6892, 'Joint torque reduction "
    "of a three dimensional redundant planar manipulator': Table 1 (D-H), Table 2 "
    "(link masses), Eq. A18 (thin-rod inertia), Section 3 (COM at link centres)")
# Paper, Section 3 and Table 1 (l1..l5 = 19..15 cm, d = 21 cm, called d_1 and d_2).
PAPER_LINK_LENGTHS_M: tuple[float, ...] = (0.19, 0.18, 0.17, 0.16, 0.15)
PAPER_OFFSET_M: float = 0.21
# Paper, Section 3: link masses without motors (760, 720, 680, 640, 600 g).
PAPER_LINK_MASSES_KG: tuple[float, ...] = (0.76, 0.72, 0.68, 0.64, 0.60)
PAPER_MOTOR_MASS_KG: float = 1.5
"""Mass of every motor (1,500 g, Section 3)."""
PAPER_BASE_MASS_KG: float = 0.0
"""Rotating-base structure without its motor (Table 2 gives m1 = 1500 g = motor 2)."""
PAPER_MOTOR_POSITION: float = 0.5
"""The paper lumps each motor into its link's mass with the COM at the link centre."""
WIDE_LIMIT_RAD: float = 2.5 * np.pi
"""Joint limits written for the planar joints: the paper gives none, and case 1
drives theta3 = 3 - 4 cos t up to 7 rad."""


def coupling_matrix(n_joints: int) -> np.ndarray:
    """Coupling (n, 3) of the proposed design, q = C @ q_motor.

    Examples
    --------
    >>> coupling_matrix(4).astype(int).tolist()
    [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 1]]
    """
    if int(n_joints) != n_joints or n_joints < 3:
        raise ValueError(f"the arm needs at least 3 joints, got {n_joints}")
    C = np.zeros((int(n_joints), 3))
    C[0, 0] = C[1, 1] = 1.0
    C[2:, 2] = 1.0
    return C


@dataclass(frozen=True)
class PlanarArmDesign:
    """Inputs of one design of the arm (SI units).

    Attributes
    ----------
    design : str
        "proposed" (3 motors, coupled joints) or "conventional" (one motor a joint).
    link_lengths : tuple of float
        Planar link lengths l1..lL [m] (D-H a of joints 2..L+1), L >= 2.
    offset : float
        Distance d [m] between the base axis and the arm plane (D-H d of joint 2).
    link_masses : tuple of float
        Structure masses [kg] of the planar links, motors excluded.
    motor_masses : tuple of float
        Mass [kg] of each motor, motor 1 (base rotation, on the fixed base) first.
    base_mass : float
        Rotating base (D-H link 1) without the motor it carries [kg].
    motor_position : float
        Where a motor sits on the link carrying it, as a fraction of the link length
        from its proximal joint: 0.5 is the link centre (the paper), 1.0 the distal
        joint (the joint it drives).
    inertia_model : str
        "paper": Eq. A18 with the link's total mass (motor included), I = m a^2 / 12
        diag(0, 1, 1) about the COM; "rigid": thin rod of the structure mass plus
        the motor as a point mass, combined about their common COM.
    """

    design: str
    link_lengths: tuple[float, ...]
    offset: float
    link_masses: tuple[float, ...]
    motor_masses: tuple[float, ...]
    base_mass: float = 0.0
    motor_position: float = PAPER_MOTOR_POSITION
    inertia_model: str = "paper"

    def __post_init__(self):
        if self.design not in DESIGNS:
            raise ValueError(f"design must be one of {DESIGNS}, got {self.design!r}")
        if self.inertia_model not in INERTIA_MODELS:
            raise ValueError(
                f"inertia_model must be one of {INERTIA_MODELS}, "
                f"got {self.inertia_model!r}")
        lengths = _positive_tuple(self.link_lengths, "link_lengths", strict=True)
        if len(lengths) < 2:
            raise ValueError(
                f"link_lengths needs >= 2 planar links, got {len(lengths)}")
        masses = _positive_tuple(self.link_masses, "link_masses")
        if len(masses) != len(lengths):
            raise ValueError(
                f"link_masses needs {len(lengths)} values, got {len(masses)}")
        n_motors = 3 if self.design == "proposed" else len(lengths) + 1
        motors = np.broadcast_to(np.asarray(self.motor_masses, float), (n_motors,)) \
            if np.ndim(self.motor_masses) == 0 else np.asarray(self.motor_masses, float)
        motors = _positive_tuple(motors, "motor_masses")
        if len(motors) != n_motors:
            raise ValueError(f"the {self.design} design has {n_motors} motors, "
                             f"motor_masses gives {len(motors)}")
        for key in ("offset", "base_mass", "motor_position"):
            value = float(self.__getattribute__(key))
            if not np.isfinite(value) or value < 0.0:
                raise ValueError(f"{key} must be finite and >= 0, got {value}")
            object.__setattr__(self, key, value)
        if self.motor_position > 1.0:
            raise ValueError(
                f"motor_position must be in [0, 1], got {self.motor_position}")
        object.__setattr__(self, "link_lengths", lengths)
        object.__setattr__(self, "link_masses", masses)
        object.__setattr__(self, "motor_masses", motors)

    @property
    def n_joints(self) -> int:
        """Number of joints (base rotation + planar joints)."""
        return len(self.link_lengths) + 1

    @property
    def n_motors(self) -> int:
        """Number of motors of this design."""
        return len(self.motor_masses)

    @property
    def motor_mass_total(self) -> float:
        """Total motor mass [kg], the fixed-base motor included."""
        return float(sum(self.motor_masses))

    @property
    def motor_carrier(self) -> tuple[int, ...]:
        """D-H link carrying each motor (0 = the fixed base)."""
        return tuple(range(self.n_motors))

    @property
    def link_total_masses(self) -> np.ndarray:
        """Masses of D-H links 1..n with their motors [kg] (Table 2)."""
        total = np.concatenate([[self.base_mass], self.link_masses])
        for motor, link in enumerate(self.motor_carrier):
            if link > 0:
                total[link - 1] += self.motor_masses[motor]
        return total

    def inertials(self) -> tuple[Inertial, ...]:
        """Inertials of D-H links 1..n in their D-H frames."""
        carried = dict.fromkeys(range(1, self.n_joints + 1), 0.0)
        for motor, link in enumerate(self.motor_carrier):
            if link > 0:
                carried[link] += self.motor_masses[motor]
        out = [Inertial(self.base_mass + carried[1], np.zeros(3), np.zeros((3, 3)))]
        for k, (a, m_rod) in enumerate(zip(self.link_lengths, self.link_masses,
                                           strict=True)):
            m_mot = carried[k + 2]
            mass = m_rod + m_mot
            # link k+2 spans x in [-a, 0] of its D-H frame; rod centre at -a/2
            x_rod, x_mot = -a / 2.0, -a * (1.0 - self.motor_position)
            x_com = (m_rod * x_rod + m_mot * x_mot) / mass if mass > 0 else x_rod
            if self.inertia_model == "paper":
                moment = mass * a**2 / 12.0  # Eq. A18 with the total link mass
            else:
                moment = (m_rod * a**2 / 12.0 + m_rod * (x_rod - x_com) ** 2
                          + m_mot * (x_mot - x_com) ** 2)
            out.append(Inertial(mass, [x_com, 0.0, 0.0],
                                np.diag([0.0, moment, moment])))
        return tuple(out)

    def robot(self, name: str | None = None) -> Robot:
        """The ``Robot`` of this design (coupled when "proposed")."""
        n = self.n_joints
        lower = np.full(n, -WIDE_LIMIT_RAD)
        lower[0] = -np.pi
        return Robot.from_dh(
            name or f"planar_redundant_{self.design}",
            a=np.concatenate([[0.0], self.link_lengths]),
            d=np.concatenate([[0.0, self.offset], np.zeros(n - 2)]),
            alpha=np.concatenate([[np.pi / 2.0], np.zeros(n - 1)]),
            lower=lower, upper=-lower, inertials=self.inertials(),
            coupling=coupling_matrix(n) if self.design == "proposed" else None,
            source=PAPER_SOURCE, brand="research prototype",
            notes=f"{self.design} design, {self.n_motors} motors of total mass "
                  f"{self.motor_mass_total:.6g} kg lumped into the link masses",
        )


def _positive_tuple(values, name: str, strict: bool = False) -> tuple[float, ...]:
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    if arr.ndim != 1 or not np.isfinite(arr).all():
        raise ValueError(f"{name} must be a list of finite numbers, got {values!r}")
    bad = arr <= 0.0 if strict else arr < 0.0
    if bad.any():
        op = ">" if strict else ">="
        raise ValueError(f"{name} must be {op} 0, got {arr.tolist()}")
    return tuple(float(x) for x in arr)


def paper_design(design: str, **changes) -> PlanarArmDesign:
    """The paper's arm (Tables 1 and 2) as a design.

    ``changes`` override inputs of ``PlanarArmDesign``.

    Examples
    --------
    >>> paper_design("conventional").link_total_masses.round(3).tolist()
    [1.5, 2.26, 2.22, 2.18, 2.14, 0.6]
    """
    n_motors = 3 if design == "proposed" else len(PAPER_LINK_LENGTHS_M) + 1
    kw = dict(link_lengths=PAPER_LINK_LENGTHS_M, offset=PAPER_OFFSET_M,
              link_masses=PAPER_LINK_MASSES_KG,
              motor_masses=(PAPER_MOTOR_MASS_KG,) * n_motors,
              base_mass=PAPER_BASE_MASS_KG)
    kw.update(changes)
    return PlanarArmDesign(design=design, **kw)


def planar_arm(design: str, *, link_lengths_m, offset_m: float, link_masses_kg,
               motor_mass_kg, base_mass_kg: float = 0.0,
               motor_position: float = PAPER_MOTOR_POSITION,
               inertia_model: str = "paper", name: str | None = None) -> Robot:
    """Build one design of the general three-motor planar arm.

    Parameters
    ----------
    design : {"proposed", "conventional"}
        Three motors with coupled joints 3..n, or one motor per joint.
    link_lengths_m : sequence of float
        Planar link lengths [m], at least two.
    offset_m : float
        Offset between base axis and arm plane [m].
    link_masses_kg : sequence of float
        Planar link structure masses [kg], without motors.
    motor_mass_kg : float or sequence of float
        Motor mass [kg], one value for all motors or one per motor (motor 1 first).
    base_mass_kg : float
        Rotating-base structure mass [kg] (motor 2 is added to it).
    motor_position : float
        Motor place on its carrying link, fraction from the proximal joint.
    inertia_model : {"paper", "rigid"}
        See ``PlanarArmDesign``.
    name : str, optional
        Robot name; default ``planar_redundant_<design>``.

    Returns
    -------
    Robot
        n = L + 1 joints; the proposed design has ``coupling`` (n, 3).

    Examples
    --------
    >>> r = planar_arm("proposed", link_lengths_m=[0.3, 0.2, 0.1], offset_m=0.05,
    ...                link_masses_kg=[1.0, 0.8, 0.5], motor_mass_kg=1.2)
    >>> r.n, r.n_actuated, [round(b.mass, 3) for b in r.inertials]
    (4, 3, [1.2, 2.2, 0.8, 0.5])
    """
    return PlanarArmDesign(
        design=design, link_lengths=link_lengths_m, offset=offset_m,
        link_masses=link_masses_kg, motor_masses=motor_mass_kg, base_mass=base_mass_kg,
        motor_position=motor_position, inertia_model=inertia_model).robot(name)


def planar_geometry(robot: Robot) -> tuple[np.ndarray, float]:
    """Planar link lengths [m] and plane offset [m] of the arm.

    Raises
    ------
    RobotDefinitionError
        If ``robot`` is not a base rotation (alpha1 = 90 deg, a1 = d1 = 0) followed by
        parallel planar joints (alpha = 0, d = 0 after joint 2) with zero offsets,
        positive signs and a tool without translation.
    """
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be an rpf.Robot (paper_design(...).robot()), "
                        f"got {type(robot).__name__}")
    tol = 1e-12
    problems = []
    if robot.n < 3:
        problems.append(f"needs >= 3 joints, has {robot.n}")
    else:
        if abs(robot.alpha[0] - np.pi / 2) > tol or abs(robot.a[0]) > tol \
                or abs(robot.d[0]) > tol:
            problems.append("joint 1 must have alpha = 90 deg, a = d = 0")
        if np.abs(robot.alpha[1:]).max() > tol or np.abs(robot.d[2:]).max() > tol:
            problems.append("joints 2..n must have alpha = 0 and joints 3..n d = 0")
        if (robot.a[1:] <= 0).any():
            problems.append("planar link lengths a2..an must be > 0")
        if np.abs(robot.theta_offset).max() > tol or (robot.joint_sign < 0).any():
            problems.append("joint offsets must be 0 and signs +1")
        if np.abs(robot.tool[:3, 3]).max() > tol:
            problems.append("the tool must not translate the end point")
    if robot.coupling is not None and robot.n >= 3 and not np.array_equal(
            robot.coupling, coupling_matrix(robot.n)):
        problems.append("coupling must be q = (q1, q2, q3, q3, ..., q3)")
    if problems:
        raise RobotDefinitionError(
            f"{robot.name}: not a three-motor planar arm: " + "; ".join(problems))
    return np.array(robot.a[1:]), float(robot.d[1])
