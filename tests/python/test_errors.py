"""The exception hierarchy: classes, ValueError mixins, structured fields, pickling."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import kinestat as ks


def test_hierarchy():
    for cls in (ks.InvalidInputError, ks.NonFiniteError, ks.DimensionError, ks.DegenerateGeometryError):
        assert issubclass(cls, ks.KinestatError) and issubclass(cls, ValueError)
    for cls in (ks.SingularPostureError, ks.SingularMatrixError, ks.UrdfError, ks.ConvergenceError, ks.InternalError):
        assert issubclass(cls, ks.KinestatError) and not issubclass(cls, ValueError)
    assert issubclass(ks.NonFiniteError, ks.InvalidInputError)
    assert ks.errors.__all__ == [
        "KinestatError", "InvalidInputError", "NonFiniteError", "DimensionError", "DegenerateGeometryError",
        "SingularPostureError", "SingularMatrixError", "UrdfError", "ConvergenceError", "InternalError",
        "UrdfNumberError", "UrdfNonFiniteError",
    ]
    # A malformed URDF number is a URDF error and a bad value; NaN/inf ones are also NonFiniteError.
    assert issubclass(ks.UrdfNumberError, ks.UrdfError) and issubclass(ks.UrdfNumberError, ks.InvalidInputError)
    assert issubclass(ks.UrdfNonFiniteError, ks.UrdfNumberError) and issubclass(ks.UrdfNonFiniteError, ks.NonFiniteError)


def test_errors_from_rust_pickle_with_their_fields(puma):
    with pytest.raises(ks.SingularPostureError) as info:
        ks.synthesize(puma.arm, np.zeros(6), puma.kp, puma.cd, puma.cr)
    back = pickle.loads(pickle.dumps(info.value))
    assert type(back) is ks.SingularPostureError
    assert str(back) == str(info.value)
    assert back.cond == info.value.cond and back.max_cond == 1e4 and back.kind == "SingularPosture"
    assert back.details == info.value.details


def test_python_side_errors_have_no_kind_by_default():
    e = ks.ConvergenceError("did not converge", iterations=50)
    assert e.kind is None and e.iterations == 50 and e.details == {"iterations": 50}
