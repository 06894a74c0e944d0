"""Worked examples from the source papers, ready to use.

>>> import numpy as np, kinestat as ks
>>> ex = ks.examples.puma_verotti2016()
>>> ex.arm.dof, ex.cd, ex.cr
(6, 0.002, 0.0017)
>>> np.round(np.degrees(ex.q))
array([  0.,  15., -40.,  30.,  44.,  66.])
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._native import SerialChain

__all__ = ["PumaExample", "puma_verotti2016", "PUMA_DH"]

#: Seed 000 Table 2: rows ``(d [m], a [m], alpha [deg], k_p [N m/rad])`` of the PUMA-like arm.
PUMA_DH = (
    (0.0, 0.0, 90.0, 550.0),
    (0.0, 0.4318, 0.0, 470.0),
    (0.15, 0.0203, -90.0, 630.0),
    (0.4318, 0.0, 90.0, 770.0),
    (0.0, 0.0, -90.0, 660.0),
    (0.0, 0.2, 0.0, 530.0),
)


@dataclass(frozen=True)
class PumaExample:
    """The §11 example of Verotti et al. 2016 (seed 000).

    ``arm`` (standard DH, tool point = origin of frame 6), ``kp`` the passive joint stiffnesses (N m/rad),
    ``q`` the posture ``q_e`` in radians (``q_deg`` in degrees), ``cd`` (m/N) and ``cr`` (rad/(N m)) the target
    local isotropic compliance, parallel arrangement.
    """

    arm: SerialChain
    kp: np.ndarray
    q: np.ndarray
    cd: float
    cr: float
    q_deg: np.ndarray = field(repr=False)
    kind: str = "local"
    arrangement: str = "parallel"


def puma_verotti2016() -> PumaExample:
    """The PUMA arm, stiffnesses, posture and targets of seed 000 §11 (eq. 85–89).

    >>> import kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> res = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
    >>> round(float(res.Kc[0, 0]), 2), round(float(res.kc[3, 3]), 2)   # eq. 88, 89
    (-22309.98, -163.36)
    """
    dh = np.array(PUMA_DH)
    arm = SerialChain.from_dh(dh[:, 0], dh[:, 1], np.radians(dh[:, 2]))
    q_deg = np.array([0.0, 15.0, -40.0, 30.0, 44.0, 66.0])
    return PumaExample(
        arm=arm,
        kp=dh[:, 3].copy(),
        q=np.radians(q_deg),
        cd=2.0e-3,
        cr=1.7e-3,
        q_deg=q_deg,
    )
