"""Bad input to the library raises a clear error, never NaN or a silent wrong answer.

Regressions of issue 10 classes 6 and 8 (gh10): NaN/inf, complex values, wrong
shapes and empty batches in kinematics, dynamics, motors, control and simulation.
"""

from __future__ import annotations

import numpy as np
import pytest

import rpf


@pytest.fixture(scope="module")
def puma():
    return rpf.load_robot("puma560")


def test_fk_complex_q_rejected_gh10(puma):
    with pytest.raises(TypeError, match="q must be real"):
        puma.fk(np.array([0, 0, 0, 0, 0, 1j]))
    with pytest.raises(TypeError, match="q must be real"):
        puma.fk([0, 0, 0, 0, 0, 0.5 + 0j])
