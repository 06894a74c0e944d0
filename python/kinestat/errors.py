"""The exception hierarchy of kinestat.

Every error raised by kinestat (from Python or from the Rust core) is a :class:`KinestatError`.
Errors about the *values a caller passed* are also :class:`ValueError`, so generic ``except ValueError``
code keeps working. Structured fields of the Rust error (``what``, ``expected``, ``found``, ``cond`` ...)
are available as attributes and in :attr:`KinestatError.details`.

>>> import numpy as np, kinestat as ks
>>> arm = ks.SerialChain.from_dh([0.0], [1.0], [0.0])
>>> try:
...     arm.fk(np.zeros(2))
... except ks.DimensionError as e:
...     (e.what, e.expected, e.found)
('q', (1,), (2,))
"""

from __future__ import annotations

from typing import Any, Dict, Optional

__all__ = [
    "KinestatError",
    "InvalidInputError",
    "NonFiniteError",
    "DimensionError",
    "DegenerateGeometryError",
    "SingularPostureError",
    "SingularMatrixError",
    "UrdfError",
    "ConvergenceError",
    "InternalError",
    "UrdfNumberError",
    "UrdfNonFiniteError",
]


class KinestatError(Exception):
    """Base class of every kinestat error.

    ``details`` holds the structured fields of the underlying Rust error; each is also an attribute.
    ``kind`` names the Rust error variant (e.g. ``"DimensionMismatch"``) when the error came from Rust.

    >>> e = KinestatError("boom", kind="Example", what="q")
    >>> (str(e), e.kind, e.what, e.details)
    ('boom', 'Example', 'q', {'kind': 'Example', 'what': 'q'})
    """

    kind: Optional[str] = None

    def __init__(self, msg: str = "", /, **details: Any) -> None:
        super().__init__(msg)
        self.details: Dict[str, Any] = dict(details)
        for key, value in details.items():
            setattr(self, key, value)


class InvalidInputError(KinestatError, ValueError):
    """An argument has a value kinestat cannot use (wrong dtype, unknown option, zero direction ...)."""


class NonFiniteError(InvalidInputError):
    """An argument contains NaN or an infinity."""


class DimensionError(KinestatError, ValueError):
    """An argument has the wrong shape or length.

    ``what`` names the argument; ``expected`` and ``found`` are shapes (tuples, ``None`` for a free
    dimension) when the binding layer checked the array, or lengths (ints) when the Rust core did.
    """


class DegenerateGeometryError(KinestatError, ValueError):
    """The geometry makes the request meaningless (coincident points, a zero-pitch screw target ...)."""


class SingularPostureError(KinestatError):
    """The arm is at (or too near) a kinematic singularity; ``cond`` is the condition number of J."""


class SingularMatrixError(KinestatError):
    """A matrix that must be inverted is singular (e.g. the serial control compliance ``C_c``)."""


class UrdfError(KinestatError):
    """The URDF could not be read, parsed, or has no usable chain between the named links."""


class ConvergenceError(KinestatError):
    """An iterative solver did not converge (``iterations``, ``residual``)."""


class InternalError(KinestatError):
    """A bug in kinestat (an internal invariant failed). Please report it."""


class UrdfNumberError(UrdfError, InvalidInputError):
    """A numeric attribute of a URDF joint is malformed: a wrong number of values or a token that is not a number.

    ``joint``, ``attribute`` (``"origin xyz"``, ``"axis xyz"``, ``"limit lower"`` ...), ``value`` (as written) and
    ``problem`` (``"count"`` with ``expected``/``found``, ``"not_a_number"`` or ``"non_finite"`` with ``token``).

    >>> import kinestat as ks
    >>> xml = '''<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="continuous">
    ...   <parent link="a"/><child link="b"/><origin xyz="1 x 2 3"/></joint></robot>'''
    >>> try:
    ...     ks.SerialChain.from_urdf_string(xml, "a", "b")
    ... except ks.UrdfNumberError as e:
    ...     (e.joint, e.attribute, e.problem, e.token)
    ('j', 'origin xyz', 'not_a_number', 'x')
    """


class UrdfNonFiniteError(UrdfNumberError, NonFiniteError):
    """A numeric attribute of a URDF joint is NaN or infinite (or overflows, like ``1e400``)."""

