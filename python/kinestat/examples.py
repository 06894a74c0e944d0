"""Robots ready to use: the worked example of Verotti et al. 2016 (§11) and two 7-DoF research arms.

Each example has ``arm`` (base to flange), ``kp`` (passive joint stiffnesses, N m/rad), ``q`` (a nominal
posture away from singularity, rad), ``cd`` (m/N) and ``cr`` (rad/(N m)), the target local isotropic
compliance. The numbers live in Rust (``isocomp::examples``), where their sources are documented: the PUMA
from Verotti et al. 2016 Table 2; the Panda from Franka's modified DH table (flange at 0.107 m); the xArm7
from the joint origins of UFACTORY's URDF. Both 7-DoF Jacobians match the URDFs of the ``example-robot-data``
package to 1e-12. Their joint stiffnesses are plausible harmonic-drive values (catalogue torsional stiffness
of the gear sizes, lowered by what is in series with the gear), not identified on a real robot.

>>> import numpy as np, kinestat as ks
>>> ex = ks.examples.puma_verotti2016()
>>> ex.arm.dof, ex.cd, ex.cr
(6, 0.002, 0.0017)
>>> np.round(np.degrees(ex.q))
array([  0.,  15., -40.,  30.,  44.,  66.])
>>> ks.examples.panda().arm.dof
7
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._native import SerialChain, _example

__all__ = ["RobotExample", "PumaExample", "puma_verotti2016", "panda", "xarm7", "by_name"]

@dataclass(frozen=True)
class RobotExample:
    """A robot, its passive joint stiffness, a nominal posture and a target local isotropic compliance.

    ``arm`` (base to flange), ``kp`` (N m/rad), ``q`` (rad; ``q_deg`` in degrees), ``cd`` (m/N), ``cr``
    (rad/(N m)); ``kind`` and ``arrangement`` are the synthesis defaults.
    """

    name: str
    arm: SerialChain
    kp: np.ndarray
    q: np.ndarray
    cd: float
    cr: float
    q_deg: np.ndarray = field(repr=False)
    kind: str = "local"
    arrangement: str = "parallel"


#: The PUMA example's type (kept as a name: the §11 example is a :class:`RobotExample`).
PumaExample = RobotExample


def by_name(name: str) -> RobotExample:
    """The example called ``name``: ``"puma"``, ``"panda"`` or ``"xarm7"``.

    >>> import kinestat as ks
    >>> ks.examples.by_name("xarm7").arm.dof
    7
    >>> ks.examples.by_name("ur5")
    Traceback (most recent call last):
    ...
    kinestat.errors.InvalidInputError: unknown example "ur5"; expected one of "puma", "panda", "xarm7"
    """
    arm, kp, q_list, cd, cr = _example(name)
    q = np.asarray(q_list, dtype=float)
    return RobotExample(
        name=name,
        arm=arm,
        kp=np.asarray(kp, dtype=float),
        q=q,
        cd=cd,
        cr=cr,
        q_deg=np.degrees(q),
    )


def puma_verotti2016() -> RobotExample:
    """The PUMA arm, stiffnesses, posture and targets of Verotti et al. 2016 §11 (eq. 85–89).

    >>> import kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> res = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
    >>> round(float(res.Kc[0, 0]), 2), round(float(res.kc[3, 3]), 2)   # eq. 88, 89
    (-22309.98, -163.36)
    """
    return by_name("puma")


def panda() -> RobotExample:
    """The Franka Emika Panda (base ``panda_link0`` to flange ``panda_link8``) at Franka's "ready" pose.

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.panda()
    >>> ex.arm.dof, ex.cd, ex.cr
    (7, 0.001, 0.02)
    >>> np.round(ex.arm.fk(np.zeros(7))[:3, 3], 3) + 0.0    # flange at the zero posture
    array([0.088, 0.   , 0.926])
    """
    return by_name("panda")


def xarm7() -> RobotExample:
    """The UFACTORY xArm7 (base ``link_base`` to flange ``link_eef``) at a bent nominal posture.

    The joint origins are those of UFACTORY's URDF (twists of ``±1.5708`` rad as written there).

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.xarm7()
    >>> ex.arm.dof, ex.kp.shape
    (7, (7,))
    >>> np.round(ex.q, 2) + 0.0
    array([ 0. , -0.5,  0. ,  0.9,  0. ,  1.4,  0. ])
    """
    return by_name("xarm7")
