"""kinestat — robot kinetostatics: screws, compliance/stiffness, force/position control of arms in contact.

Conventions: spatial vectors are **linear-first**, twists ``[δp; δθ]`` and wrenches ``[f; m]``, each referred
to a reference point (default: the origin of the frame its components are written in). Lengths in metres,
angles in radians (the CLI takes degrees), float64 numpy arrays in and out.

>>> import numpy as np, kinestat as ks
>>> arm = ks.SerialChain.from_dh([0.0, 0.0], [1.0, 1.0], [0.0, 0.0])   # planar 2R, unit links
>>> arm.fk([np.pi / 2, 0.0])[:3, 3].round(12) + 0.0
array([0., 2., 0.])
>>> ks.screw_of_wrench([0, 0, 1, 0, 0, 0.5], point=[1, 0, 0]).pitch
0.5

Subpackages: :mod:`kinestat.examples` (the papers' worked examples), :mod:`kinestat.impedance`,
:mod:`kinestat.hybrid`, :mod:`kinestat.sim`, :mod:`kinestat.preload` (imported on first use), :mod:`kinestat.plot`
(needs matplotlib), :mod:`kinestat.testing` (hypothesis strategies and assertions for property tests of your own
arms); workspace studies :func:`kinestat.sweep` (``kinestat[sweep]``: xarray, dask, zarr, imported only when used);
:mod:`kinestat.redundant` (7-DoF arms: the null-space basis of ``nullspace_stiffness``, the elbow drift);
:mod:`kinestat.panda_study` (the Panda in MuJoCo, imported on first use);
:mod:`kinestat.identify` (stiffness from measurements).
"""

from __future__ import annotations

import importlib
from typing import Any, List

from . import _native, errors, examples, redundant
from ._native import (
    Screw,
    SerialChain,
    adjoint,
    adjoint_dual,
    compliance_at,
    reciprocal_product,
    SweepKernel,
    screw_of_twist,
    screw_of_wrench,
    se3_exp,
    se3_log,
    skew,
    so3_exp,
    so3_log,
    stiffness_at,
    twist_at,
    twist_shift,
    wrench_at,
    wrench_shift,
)
from .synthesis import (
    ARRANGEMENTS,
    BATCH_OUTPUTS,
    KINDS,
    OUTPUTS,
    BatchResult,
    Classification,
    SynthesisResult,
    Synthesizer,
    classify,
    synthesize,
    synthesize_batch,
)
from .loaded import (
    LoadedStiffness,
    PreloadedSynthesisResult,
    loaded,
    loaded_compliance,
    loaded_compliance_batch,
    loaded_stiffness,
    loaded_stiffness_batch,
    synthesize_preloaded,
)
from .sweep import Grid, Samples, grid, samples, sweep
from .identify import design_postures, fit_stiffness, identify_joint_stiffness
from .errors import (
    ConvergenceError,
    DegenerateGeometryError,
    DimensionError,
    InternalError,
    InvalidInputError,
    KinestatError,
    NonFiniteError,
    SingularMatrixError,
    SingularPostureError,
    UrdfError,
    UrdfNonFiniteError,
    UrdfNumberError,
)

__version__: str = _native.__version__

__all__ = [
    "__version__",
    "SerialChain",
    "Screw",
    "screw_of_wrench",
    "screw_of_twist",
    "skew",
    "twist_shift",
    "wrench_shift",
    "twist_at",
    "wrench_at",
    "compliance_at",
    "stiffness_at",
    "adjoint",
    "adjoint_dual",
    "reciprocal_product",
    "se3_exp",
    "se3_log",
    "so3_exp",
    "so3_log",
    "synthesize",
    "synthesize_batch",
    "Synthesizer",
    "classify",
    "sweep",
    "grid",
    "samples",
    "Grid",
    "Samples",
    "SweepKernel",
    "SynthesisResult",
    "BatchResult",
    "Classification",
    "KINDS",
    "ARRANGEMENTS",
    "OUTPUTS",
    "BATCH_OUTPUTS",
    "loaded",
    "loaded_compliance",
    "loaded_compliance_batch",
    "loaded_stiffness",
    "loaded_stiffness_batch",
    "synthesize_preloaded",
    "LoadedStiffness",
    "PreloadedSynthesisResult",
    "fit_stiffness",
    "identify_joint_stiffness",
    "design_postures",
    "identify",
    "examples",
    "redundant",
    "errors",
    "KinestatError",
    "InvalidInputError",
    "NonFiniteError",
    "DimensionError",
    "DegenerateGeometryError",
    "SingularPostureError",
    "SingularMatrixError",
    "UrdfError",
    "UrdfNumberError",
    "UrdfNonFiniteError",
    "ConvergenceError",
    "InternalError",
]

# Submodules imported on first attribute access: they may pull in optional dependencies (matplotlib, mujoco)
# or be developed independently, and `import kinestat` must stay light and never fail because of them.
_LAZY_SUBMODULES = ("impedance", "hybrid", "sim", "plot", "cli", "preload", "testing")


def __getattr__(name: str) -> Any:
    if name in _LAZY_SUBMODULES:
        module = importlib.import_module(f".{name}", __name__)
        globals()[name] = module
        return module
    raise AttributeError(f"module 'kinestat' has no attribute {name!r}")


def __dir__() -> List[str]:
    return sorted(set(globals()) | set(_LAZY_SUBMODULES))
