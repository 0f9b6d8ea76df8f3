"""The thesis separation of the dynamics into A, B, C, G (RPFDM, Eq. 98).

``tau = A(q) qdd + B(q) [qd qd] + C(q) [qd^2] + G(q)`` with ``[qd qd]`` the
n(n-1)/2 products ``qd1 qd2, qd1 qd3, ..., qd1 qdn, qd2 qd3, ..., qd(n-1) qdn`` and
``[qd^2]`` the squared velocities.

Notes
-----
The thesis obtains the elements symbolically (MAPLE, the Automatic Separation Method
of Eqs. 116-132). rpf obtains them numerically by exact probes of the recursive
Newton-Euler algorithm: at a fixed q the velocity torque ``h(qd) = rnea(q, qd, 0) -
G(q)`` is a quadratic form in qd, so

- ``C[:, i] = h(e_i)`` (the centrifugal column of joint i),
- ``B[:, (i, j)] = h(e_i + e_j) - h(e_i) - h(e_j)`` (polarisation identity),
- ``A = crba(q)``, ``G = rnea(q, 0, 0)``.

This is exact up to round-off (no finite differences), costs one ``crba`` and
n(n+1)/2 + 1 ``rnea`` calls (22 for six joints), and needs only ``rnea`` and
``crba``, which Pinocchio also provides for mimic-joint models where its derivative
algorithms (``computeRNEADerivatives``) raise.
"""

from __future__ import annotations

import functools

import numpy as np
import pinocchio as pin

from rpf.dynamics._models import ctx_of, joint_array
from rpf.dynamics.rigid import symmetrised


@functools.cache
def pair_indices(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Index arrays (i, j), i < j, of the velocity products in the thesis order."""
    i, j = np.triu_indices(n, 1)
    i.setflags(write=False)
    j.setflags(write=False)
    return i, j


def velocity_products(qd) -> np.ndarray:
    """The vector ``[qd qd]`` of thesis Eq. 98 (products qd_i qd_j, i < j).

    Parameters
    ----------
    qd : array_like, shape (n,) or (N, n)
        Joint velocities [rad/s].

    Returns
    -------
    ndarray, shape (n(n-1)/2,) or (N, n(n-1)/2)
        ``qd1 qd2, qd1 qd3, ..., qd1 qdn, qd2 qd3, ..., qd(n-1) qdn`` [rad^2/s^2].

    Examples
    --------
    >>> velocity_products([1.0, 2.0, 3.0]).tolist()
    [2.0, 3.0, 6.0]
    """
    qd = np.asarray(qd)
    if qd.ndim not in (1, 2) or qd.shape[-1] < 1:
        raise ValueError(f"qd must have shape (n,) or (N, n), got {qd.shape}")
    qd = joint_array(qd, qd.shape[-1], "qd")
    i, j = pair_indices(qd.shape[-1])
    return qd[..., i] * qd[..., j]


@functools.cache
def _probes(n: int) -> np.ndarray:
    i, j = pair_indices(n)
    eye = np.eye(n)
    out = np.concatenate([eye, eye[i] + eye[j]])
    out.setflags(write=False)
    return out


def _separate_row(ctx, q):
    model, data, n = ctx.model, ctx.data, ctx.n
    zero = ctx.zero
    G = pin.rnea(model, data, q, zero, zero).copy()
    probes = _probes(n)
    H = np.empty((probes.shape[0], n))
    for k in range(probes.shape[0]):
        H[k] = pin.rnea(model, data, q, probes[k], zero)
    H -= G
    i, j = pair_indices(n)
    C = H[:n].T.copy()
    B = (H[n:] - H[i] - H[j]).T
    A = symmetrised(pin.crba(model, data, q))
    return A, B, C, G


def separate(robot, q):
    """Separate the rigid-body dynamics at q into A, B, C, G (thesis Eq. 98).

    Parameters
    ----------
    robot : Robot or pinocchio.Model or (Model, Data)
    q : array_like, shape (n,) or (N, n)
        Joint positions [rad].

    Returns
    -------
    A : ndarray, shape (n, n)
        Inertia matrix [kg m^2].
    B : ndarray, shape (n, n(n-1)/2)
        Coriolis matrix multiplying ``velocity_products(qd)`` [kg m^2].
    C : ndarray, shape (n, n)
        Centrifugal matrix multiplying ``qd**2`` [kg m^2].
    G : ndarray, shape (n,)
        Gravity torques [N m].

    A batch q of shape (N, n) adds a leading axis N to each output.

    Notes
    -----
    Computed by exact RNEA probes (see the module notes). ``B[k, (i, j)]`` is
    twice the Christoffel symbol ``Gamma_k,ij`` and ``C[k, i] = Gamma_k,ii``, the
    convention of thesis Eq. 98 and of Armstrong et al. (1986).

    Examples
    --------
    >>> import numpy as np
    >>> from rpf import load_robot
    >>> robot = load_robot("puma560")
    >>> A, B, C, G = separate(robot, robot.q_home)
    >>> B.shape
    (6, 15)
    """
    ctx = ctx_of(robot)
    n = ctx.n
    q = joint_array(q, n, "q")
    if q.ndim == 1:
        return _separate_row(ctx, q)
    if q.shape[0] == 0:
        return (np.empty((0, n, n)), np.empty((0, n, n * (n - 1) // 2)),
                np.empty((0, n, n)), np.empty((0, n)))
    rows = [_separate_row(ctx, row) for row in q]
    return tuple(np.stack([r[k] for r in rows]) for k in range(4))


def torque_from_separation(A, B, C, G, qd, qdd) -> np.ndarray:
    """Evaluate thesis Eq. 98, ``A qdd + B [qd qd] + C [qd^2] + G`` [N m]."""
    G = np.asarray(G, dtype=float)
    n = G.shape[-1] if G.ndim else 0
    qd = joint_array(qd, n, "qd")
    qdd = joint_array(qdd, n, "qdd")
    for name, M, cols in (("A", A, n), ("B", B, n * (n - 1) // 2), ("C", C, n)):
        if np.shape(M)[-2:] != (n, cols):
            raise ValueError(
                f"{name} must have shape ({n}, {cols}) or (N, {n}, {cols}) for "
                f"G of shape {G.shape}, got {np.shape(M)}"
            )
    qq = velocity_products(qd)
    return (
        np.einsum("...ij,...j->...i", A, qdd)
        + np.einsum("...ij,...j->...i", B, qq)
        + np.einsum("...ij,...j->...i", C, qd**2)
        + G
    )
