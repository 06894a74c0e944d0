"""Workspace studies: the isotropic-compliance synthesis and its metrics over many postures.

:func:`sweep` maps, over postures ``Q`` of an arm, where the isotropic compliance of Verotti et al. 2016 is
achievable and stable, how large the joint control gains must be, how far the arm is from singularity and how
far the passive arm is from isotropy. It returns an ``xarray.Dataset`` with one data variable per metric over
the dimension ``posture`` and the joint values ``q1 … qn`` (radians) as coordinates:

=================== ==========================================================================================
``cond``            cond₂(J) at the tool point (σ_max/σ_min; defined at every posture)
``sigma_min``       the smallest singular value of J
``manipulability``  √det(J Jᵀ) (Yoshikawa's measure)
``feasible``        the synthesis accepted the posture and the controlled arm is stable
``stability_margin`` the smallest eigenvalue of sym(k_p + k_c) (serial arrangement: of the springs in
                    series, sym((k_p⁻¹ + k_c⁻¹)⁻¹)); NaN where the synthesis refused the posture
``kc_max``          the largest |k_c[i, j]|, the gain the joint servos must deliver (NaN where refused)
``passive_angle``   the worst angle, degrees, between displacement and force over unit forces at the tool for
                    the passive arm alone: ``asin((a₁ − a₃)/(a₁ + a₃))``, ``a₁ ≥ a₃`` the extreme eigenvalues
                    of the translational block ``A`` of ``C_p`` (NaN where refused)
=================== ==========================================================================================

``Q`` is an ``(N, n)`` array, a dask array, a :func:`grid` (expanded chunk by chunk, never whole) or
:func:`samples` (uniform random postures, generated chunk by chunk from a seed). In-process (the default) the
chunks run one after the other through the Rust kernel (rayon over the cores, GIL released), with a progress
bar. With ``client=`` (a ``dask.distributed.Client``) or a dask array ``Q`` the result is lazy: each chunk is a
task that calls the same kernel on a worker, and ``ds.to_zarr(path)`` writes it without ever holding it
whole. The numbers are the same bits either way (chunks start on the kernel's four-posture packs).

Needs the extra ``kinestat[sweep]`` (xarray, dask[distributed], zarr, tqdm); ``import kinestat`` does not import
them.

>>> import numpy as np, kinestat as ks
>>> ex = ks.examples.puma_verotti2016()
>>> ds = ks.sweep(ex.arm, ex.q[None, :], ex.kp, ex.cd, ex.cr, progress=False)
>>> bool(ds.feasible[0]), round(float(ds.cond[0]), 2)
(True, 15.0)
>>> g = ks.grid([(-np.pi, np.pi, 5), (0.0, 1.0, 3)] + [(0.3, 0.3, 1)] * 4)
>>> g
Grid(shape=(5, 3, 1, 1, 1, 1), size=15)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._native import SerialChain, SweepKernel

__all__ = [
    "METRICS",
    "Grid",
    "Samples",
    "grid",
    "samples",
    "sample_postures",
    "sweep",
    "feasible_fraction",
    "plot_sweep",
    "main",
]

#: The metric names, in the order of the data variables.
METRICS: Tuple[str, ...] = tuple(SweepKernel.metric_names())

#: Postures per chunk by default: 6 MB of postures per chunk for a 6-joint arm.
DEFAULT_CHUNK = 1 << 18

#: Chunk sizes are rounded up to a multiple of this (the kernel's rayon tasks; a multiple of its four-posture
#: packs, so that any chunking gives the bits of one big call).
CHUNK_ALIGN = 256

#: Postures per block of :func:`samples`: the random stream is fixed per block, so the postures do not depend on
#: the chunk size or on where the chunks run.
SAMPLE_BLOCK = 1 << 16

#: Histograms of :func:`plot_sweep` read at most this many postures.
PLOT_POSTURES = 1_000_000


def _import(name: str) -> Any:
    import importlib

    try:
        return importlib.import_module(name)
    except ImportError as e:
        raise ImportError(
            f"kinestat sweeps need {name.split('.')[0]}: pip install 'kinestat[sweep]'"
        ) from e


@dataclass(frozen=True)
class Grid:
    """A joint grid, the Cartesian product of ``numpy.linspace(lo, hi, steps)`` per joint, in C order (the last
    joint fastest). Expanded chunk by chunk (:meth:`block`), never whole.

    >>> import kinestat as ks
    >>> g = ks.grid([(0.0, 1.0, 3), (-1.0, 1.0, 2)])
    >>> g.size, g.dof
    (6, 2)
    >>> g.block(1, 4)
    array([[ 0. ,  1. ],
           [ 0.5, -1. ],
           [ 0.5,  1. ]])
    """

    axes: Tuple[Tuple[float, float, int], ...]

    @property
    def shape(self) -> Tuple[int, ...]:
        """The number of steps per joint."""
        return tuple(s for _, _, s in self.axes)

    @property
    def size(self) -> int:
        """The number of postures."""
        return int(np.prod(self.shape, dtype=np.int64))

    @property
    def dof(self) -> int:
        """The number of joints."""
        return len(self.axes)

    def values(self, joint: int) -> np.ndarray:
        """The grid values of ``joint`` (0-based).

        >>> import kinestat as ks
        >>> ks.grid([(0.0, 1.0, 3)]).values(0)
        array([0. , 0.5, 1. ])
        """
        lo, hi, steps = self.axes[joint]
        return np.linspace(lo, hi, steps)

    def block(self, start: int, stop: int) -> np.ndarray:
        """Postures ``start … stop − 1`` as an ``(stop − start, n)`` float64 array."""
        idx = np.unravel_index(np.arange(start, stop, dtype=np.int64), self.shape)
        out = np.empty((stop - start, self.dof))
        for j, i in enumerate(idx):
            out[:, j] = self.values(j)[i]
        return out

    def __repr__(self) -> str:
        return f"Grid(shape={self.shape}, size={self.size})"

    def to_dask(self, chunk: Optional[int] = None) -> Any:
        """The postures as a lazy dask array, one task per ``chunk`` postures (needs ``kinestat[sweep]``)."""
        return _to_dask(self, chunk)


def _to_dask(source: Any, chunk: Optional[int]) -> Any:
    """A lazy ``(N, n)`` dask array of a :class:`Grid` or :class:`Samples`, one generating task per chunk."""
    da = _import("dask.array")
    dask = _import("dask")
    size = _chunk_size(chunk)
    parts = [
        da.from_delayed(dask.delayed(source.block, pure=True)(s, min(source.size, s + size)),
                        shape=(min(source.size, s + size) - s, source.dof), dtype=np.float64)
        for s in range(0, source.size, size)
    ]
    if not parts:
        return da.zeros((0, source.dof), chunks=(size, source.dof))
    return da.concatenate(parts)


def grid(axes: Sequence[Tuple[float, float, int]]) -> Grid:
    """A joint grid: one ``(lo, hi, steps)`` per joint (``steps = 1`` holds a joint at ``lo``), lazily expanded.

    >>> import kinestat as ks
    >>> ks.grid([(0.0, 1.0, 0)])
    Traceback (most recent call last):
    ...
    kinestat.errors.InvalidInputError: grid axis 0: steps must be an integer >= 1, got 0
    """
    from .errors import InvalidInputError, NonFiniteError

    out = []
    for j, ax in enumerate(axes):
        try:
            lo, hi, steps = ax
        except (TypeError, ValueError):
            raise InvalidInputError(f"grid axis {j}: expected (lo, hi, steps), got {ax!r}") from None
        if isinstance(steps, bool) or int(steps) != steps or int(steps) < 1:
            raise InvalidInputError(f"grid axis {j}: steps must be an integer >= 1, got {steps!r}")
        lo, hi = float(lo), float(hi)
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise NonFiniteError(f"grid axis {j}: lo and hi must be finite, got ({lo}, {hi})")
        out.append((lo, hi, int(steps)))
    if not out:
        raise InvalidInputError("grid: expected at least one axis")
    return Grid(tuple(out))


@dataclass(frozen=True)
class Samples:
    """``count`` postures drawn uniformly per joint from ``bounds`` (``(n, 2)``, radians), from ``seed``:
    block ``b`` of :data:`SAMPLE_BLOCK` postures is drawn by ``numpy.random.default_rng([seed, b])``, so any
    posture range is generated on its own (:meth:`block`) with the same numbers.

    >>> import kinestat as ks
    >>> s = ks.samples(ks.examples.puma_verotti2016().arm, 10, seed=3)
    >>> s.block(0, 10).shape, bool((s.block(4, 6) == s.block(0, 10)[4:6]).all())
    ((10, 6), True)
    """

    count: int
    seed: int
    bounds: Tuple[Tuple[float, float], ...]

    @property
    def size(self) -> int:
        """The number of postures."""
        return self.count

    @property
    def dof(self) -> int:
        """The number of joints."""
        return len(self.bounds)

    def block(self, start: int, stop: int) -> np.ndarray:
        """Postures ``start … stop − 1`` as an ``(stop − start, n)`` float64 array."""
        lo = np.array([b[0] for b in self.bounds])
        hi = np.array([b[1] for b in self.bounds])
        parts = []
        first, last = start // SAMPLE_BLOCK, (max(stop, start + 1) - 1) // SAMPLE_BLOCK
        for b in range(first, last + 1):
            b0 = b * SAMPLE_BLOCK
            n = min(SAMPLE_BLOCK, self.count - b0)
            u = np.random.default_rng([self.seed, b]).random((n, self.dof))
            s, e = max(start, b0) - b0, min(stop, b0 + n) - b0
            parts.append(lo + (hi - lo) * u[s:e])
        if not parts or stop <= start:
            return np.empty((0, self.dof))
        return np.concatenate(parts)

    def to_dask(self, chunk: Optional[int] = None) -> Any:
        """The postures as a lazy dask array, one task per ``chunk`` postures (needs ``kinestat[sweep]``)."""
        return _to_dask(self, chunk)

    def __repr__(self) -> str:
        return f"Samples(count={self.count}, seed={self.seed}, dof={self.dof})"


def sample_postures(arm: SerialChain) -> Tuple[Tuple[float, float], ...]:
    """The per-joint range the random samples are drawn from: the arm's joint limits (``arm.limits``) where
    they are finite, and ``[−π, π]`` on the unbounded side of a revolute joint (continuous joints, DH chains
    given no limits). An unbounded prismatic joint has no natural range: :class:`~kinestat.InvalidInputError`
    (give the chain its limits with ``with_limits``).

    >>> import numpy as np, kinestat as ks
    >>> from kinestat.sweep import sample_postures
    >>> arm = ks.examples.panda().arm                     # a DH chain: unbounded
    >>> sample_postures(arm)[0]
    (-3.141592653589793, 3.141592653589793)
    >>> limited = arm.with_limits([[-2.9, 2.9], [-1.76, 1.76], [-2.9, 2.9], [-3.07, -0.07], [-2.9, 2.9],
    ...                            [-0.02, 3.75], [-2.9, 2.9]])
    >>> sample_postures(limited)[3]
    (-3.07, -0.07)
    """
    from .errors import InvalidInputError

    ranges = []
    for i, ((lo, hi), kind) in enumerate(zip(np.asarray(arm.limits, dtype=float), arm.joint_types)):
        if kind != "revolute" and not (math.isfinite(lo) and math.isfinite(hi)):
            raise InvalidInputError(
                f"samples: prismatic joint {i} is unbounded; give the chain limits with with_limits",
                what="limits",
            )
        ranges.append((float(lo) if math.isfinite(lo) else -math.pi, float(hi) if math.isfinite(hi) else math.pi))
    return tuple(ranges)


def samples(arm: SerialChain, count: int, seed: int = 0) -> Samples:
    """``count`` uniform random postures of ``arm`` from ``seed`` (see :class:`Samples` and
    :func:`sample_postures`), generated chunk by chunk.

    >>> import kinestat as ks
    >>> ks.samples(ks.examples.puma_verotti2016().arm, 100, seed=1)
    Samples(count=100, seed=1, dof=6)
    """
    from .errors import InvalidInputError

    if isinstance(count, bool) or int(count) != count or int(count) < 0:
        raise InvalidInputError(f"samples: count must be an integer >= 0, got {count!r}")
    if isinstance(seed, bool) or int(seed) != seed or int(seed) < 0:
        raise InvalidInputError(f"samples: seed must be an integer >= 0, got {seed!r}")
    return Samples(int(count), int(seed), sample_postures(arm))


PostureSource = Union[np.ndarray, Grid, Samples, Any]


def _chunk_size(chunk: Optional[int]) -> int:
    from .errors import InvalidInputError

    if chunk is None:
        return DEFAULT_CHUNK
    if isinstance(chunk, bool) or int(chunk) != chunk or int(chunk) < 1:
        raise InvalidInputError(f"chunk must be an integer >= 1, got {chunk!r}")
    return -(-int(chunk) // CHUNK_ALIGN) * CHUNK_ALIGN


def _is_dask_array(x: Any) -> bool:
    return type(x).__module__.startswith("dask.array")


@dataclass(frozen=True)
class _Spec:
    """Everything a worker needs to build the kernel (picklable: the arm pickles)."""

    arm: SerialChain
    kp: np.ndarray
    cd: float
    cr: float
    kind: str
    arrangement: str
    tool_point: Optional[np.ndarray]
    max_cond: float
    wrench: Optional[np.ndarray]
    wrench_point: Optional[np.ndarray]
    twist_axis_offset: Optional[np.ndarray]
    reproducible: bool

    def kernel(self) -> SweepKernel:
        return SweepKernel(
            self.arm, self.kp, self.cd, self.cr, kind=self.kind, arrangement=self.arrangement,
            tool_point=self.tool_point, max_cond=self.max_cond, wrench=self.wrench,
            wrench_point=self.wrench_point, twist_axis_offset=self.twist_axis_offset,
            reproducible=self.reproducible,
        )


def _run_block(spec: _Spec, q: np.ndarray, metrics: Tuple[str, ...]) -> Dict[str, np.ndarray]:
    """One chunk on a worker: the kernel over the postures ``q``."""
    return dict(spec.kernel().run(np.ascontiguousarray(q, dtype=np.float64), list(metrics)))


def _dataset(
    data: Dict[str, Any], qcols: Sequence[Any], attrs: Dict[str, Any]
) -> Any:
    xr = _import("xarray")
    coords = {f"q{j + 1}": ("posture", c) for j, c in enumerate(qcols)}
    ds = xr.Dataset({m: ("posture", v) for m, v in data.items()}, coords=coords, attrs=attrs)
    for j in range(len(qcols)):
        ds[f"q{j + 1}"].attrs.update(units="rad (or m, prismatic)", long_name=f"joint {j + 1}")
    units = {
        "cond": "1", "sigma_min": "m or rad per joint unit (mixed rows)", "manipulability": "mixed",
        "stability_margin": "N m/rad", "kc_max": "N m/rad", "passive_angle": "deg",
    }
    for m in data:
        if m in units:
            ds[m].attrs["units"] = units[m]
    return ds


def sweep(
    arm: SerialChain,
    Q: PostureSource,
    kp: Any,
    cd: float,
    cr: float,
    *,
    kind: str = "local",
    arrangement: str = "parallel",
    metrics: Optional[Sequence[str]] = None,
    chunk: Optional[int] = None,
    client: Any = None,
    progress: bool = True,
    tool_point: Any = None,
    max_cond: float = 1e4,
    wrench: Any = None,
    wrench_point: Any = None,
    twist_axis_offset: Any = None,
    reproducible: bool = False,
) -> Any:
    """The metrics of the synthesis of ``kind`` in ``arrangement`` (target ``c_d``, ``c_r``) over the postures
    ``Q``, as an ``xarray.Dataset`` (see the module docs for the metrics and the sources ``Q`` may be).

    ``metrics`` picks data variables (default all, :data:`METRICS`); ``chunk`` postures per task (default
    :data:`DEFAULT_CHUNK`, rounded up to a multiple of :data:`CHUNK_ALIGN`). In-process the chunks stream
    through the kernel with a tqdm progress bar (``progress``); with ``client`` or a dask ``Q`` the dataset is
    lazy (compute it, or ``to_zarr`` it, on the cluster; watch it with ``dask.distributed.progress``). Arms
    with 6 joints run the fast batch; others the general synthesis per posture (same metrics, slower). A
    screw-kind ``wrench`` ``[f; m]`` is fixed in the base frame, its moment about ``wrench_point`` (default the
    base origin). ``reproducible`` makes the 6-joint bits independent of the CPU (about a third slower).

    Invalid inputs raise the errors of :class:`kinestat.SweepKernel` (``DimensionError`` for a ``Q`` of the
    wrong width, ``NonFiniteError`` for NaN postures, ``InvalidInputError`` for an unknown metric, …).

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> ds = ks.sweep(ex.arm, np.array([ex.q, np.zeros(6)]), ex.kp, ex.cd, ex.cr,
    ...               metrics=["feasible", "kc_max"], progress=False)
    >>> ds.feasible.values, bool(np.isnan(ds.kc_max.values[1]))    # q = 0 is a wrist singularity
    (array([ True, False]), True)
    """
    from .errors import DimensionError, InvalidInputError

    names = tuple(METRICS if metrics is None else metrics)
    for m in names:
        if m not in METRICS:
            raise InvalidInputError(f"unknown metric {m!r}: expected any of {list(METRICS)}")
    if len(set(names)) != len(names):
        raise InvalidInputError(f"metrics listed twice: {list(names)}")
    size = _chunk_size(chunk)

    def opt(x: Any) -> Optional[np.ndarray]:
        return None if x is None else np.asarray(x, dtype=np.float64)

    spec = _Spec(
        arm, np.asarray(kp, dtype=np.float64), float(cd), float(cr), kind, arrangement, opt(tool_point),
        float(max_cond), opt(wrench), opt(wrench_point), opt(twist_axis_offset), bool(reproducible),
    )
    kernel = spec.kernel()  # validates everything once, here, before any chunk runs
    n = kernel.dof
    attrs = {
        "cd": float(cd), "cr": float(cr), "kind": kind, "arrangement": arrangement, "max_cond": float(max_cond),
        "dof": n, "reproducible": int(bool(reproducible)),
    }
    if isinstance(Q, Grid):
        attrs["grid_shape"] = list(Q.shape)
        attrs["grid_axes"] = [list(a) for a in Q.axes]
    if isinstance(Q, (Grid, Samples)):
        if Q.dof != n:
            raise DimensionError(f"Q: the posture source has {Q.dof} joints, the arm {n}")
    if client is not None or _is_dask_array(Q):
        return _sweep_dask(spec, Q, names, size, n, attrs)
    return _sweep_local(kernel, Q, names, size, n, attrs, progress)


def _sweep_local(
    kernel: SweepKernel, Q: PostureSource, names: Tuple[str, ...], size: int, n: int, attrs: Dict[str, Any],
    progress: bool,
) -> Any:
    if isinstance(Q, (Grid, Samples)):
        count = Q.size
        source: Any = Q
    else:
        arr = np.asarray(Q)
        if arr.ndim != 2 or arr.shape[1] != n:
            # The kernel raises the typed DimensionError for this.
            kernel.run(arr, list(names))
        count = arr.shape[0]
        source = arr
    out: Dict[str, np.ndarray] = {
        m: np.empty(count, dtype=bool if m == "feasible" else np.float64) for m in names
    }
    qcols = np.empty((n, count))
    bar = _progress_bar(count, progress)
    try:
        for start in range(0, count, size):
            stop = min(count, start + size)
            q = source.block(start, stop) if isinstance(source, (Grid, Samples)) else source[start:stop]
            res = kernel.run(q, list(names))
            for m in names:
                out[m][start:stop] = res[m]
            qcols[:, start:stop] = np.asarray(q).T
            if bar is not None:
                bar.update(stop - start)
    finally:
        if bar is not None:
            bar.close()
    return _dataset(out, list(qcols), attrs)


def _progress_bar(total: int, progress: bool) -> Any:
    if not progress or total == 0:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:  # progress is a nicety: without tqdm the sweep runs silently
        return None
    return tqdm(total=total, unit="posture", unit_scale=True, desc="sweep")


def _sweep_dask(
    spec: _Spec, Q: Any, names: Tuple[str, ...], size: int, n: int, attrs: Dict[str, Any]
) -> Any:
    da = _import("dask.array")
    dask = _import("dask")
    if isinstance(Q, (Grid, Samples)):
        Q = Q.to_dask(size)
    elif not _is_dask_array(Q):
        arr = np.ascontiguousarray(Q, dtype=np.float64)
        if arr.ndim != 2 or arr.shape[1] != n:
            spec.kernel().run(arr, list(names))  # the typed DimensionError
        Q = da.from_array(arr, chunks=(size, n))
    if Q.ndim != 2 or Q.shape[1] != n:
        from .errors import DimensionError

        raise DimensionError(f"Q: expected shape (N, {n}), found {Q.shape}")
    Qd = Q.astype(np.float64).rechunk({0: size, 1: -1})
    blocks: List[Any] = list(Qd.to_delayed().ravel())
    lengths = list(Qd.chunks[0])
    run = dask.delayed(_run_block, pure=True)
    data: Dict[str, Any] = {}
    results = [run(spec, b, names) for b in blocks]
    for m in names:
        dtype = bool if m == "feasible" else np.float64
        parts = [da.from_delayed(r[m], shape=(ln,), dtype=dtype) for r, ln in zip(results, lengths)]
        data[m] = da.concatenate(parts) if parts else da.zeros((0,), dtype=dtype)
    qcols = [Qd[:, j] for j in range(n)]
    return _dataset(data, qcols, attrs)


def feasible_fraction(ds: Any) -> float:
    """The fraction of the dataset's postures where the isotropic compliance is feasible (computed if lazy).

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> from kinestat.sweep import feasible_fraction
    >>> feasible_fraction(ks.sweep(ex.arm, np.array([ex.q, np.zeros(6)]), ex.kp, ex.cd, ex.cr, progress=False))
    0.5
    """
    f = ds["feasible"]
    if f.size == 0:
        return float("nan")
    return float(f.mean())


def _slice_maps(ds: Any) -> Optional[Tuple[str, str, Dict[str, np.ndarray], np.ndarray, np.ndarray]]:
    """A grid dataset with exactly two varying joints as 2-D maps: ``(qa, qb, maps, xa, xb)``."""
    shape = ds.attrs.get("grid_shape")
    axes = ds.attrs.get("grid_axes")
    if shape is None or axes is None:
        return None
    shape = [int(s) for s in np.atleast_1d(shape)]
    axes = np.asarray(axes, dtype=float).reshape(-1, 3)
    varying = [j for j, s in enumerate(shape) if s > 1]
    if len(varying) != 2:
        return None
    a, b = varying
    maps = {}
    for m in ds.data_vars:
        maps[m] = np.asarray(ds[m].values, dtype=float).reshape(shape).squeeze()
    xa = np.linspace(axes[a][0], axes[a][1], shape[a])
    xb = np.linspace(axes[b][0], axes[b][1], shape[b])
    return f"q{a + 1}", f"q{b + 1}", maps, xa, xb


def plot_sweep(ds: Any, path: str, slice_ds: Any = None, title: Optional[str] = None) -> Any:
    """Save a figure of a sweep to ``path``: two-joint slice maps of each metric (from ``slice_ds``, or from
    ``ds`` itself, when it is a :func:`grid` sweep with two varying joints, the others fixed), histograms of
    each metric over ``ds`` with the feasible fraction. Needs matplotlib (``kinestat[plot]``). Returns the
    figure. Histograms of more than :data:`PLOT_POSTURES` postures use the first that many (a random subset
    for :func:`samples`).
    """
    from .plot import _pyplot

    if ds.sizes["posture"] > PLOT_POSTURES:
        ds = ds.isel(posture=slice(0, PLOT_POSTURES))
    plt = _pyplot()
    maps = _slice_maps(slice_ds if slice_ds is not None else ds)
    floats = [m for m in ds.data_vars if m != "feasible"]
    ncols = max(len(floats), 1) + (1 if "feasible" in ds.data_vars else 0)
    nrows = 2 if maps is not None else 1
    fig, axs = plt.subplots(nrows, ncols, figsize=(3.2 * ncols, 3.0 * nrows), squeeze=False)
    log_metrics = {"cond", "kc_max", "manipulability", "sigma_min"}
    if maps is not None:
        qa, qb, mm, xa, xb = maps
        for k, m in enumerate(list(mm)):
            if k >= ncols:
                break
            ax = axs[0][k]
            z = mm[m].astype(float)
            if m in log_metrics:
                with np.errstate(divide="ignore", invalid="ignore"):
                    z = np.log10(np.abs(z))
                label = f"log10 {m}"
            else:
                label = m
            im = ax.pcolormesh(np.degrees(xb), np.degrees(xa), z, shading="auto")
            fig.colorbar(im, ax=ax)
            ax.set_title(label, fontsize=9)
            ax.set_xlabel(f"{qb} (deg)")
            ax.set_ylabel(f"{qa} (deg)")
    row = axs[-1]
    values = {m: np.asarray(ds[m].values) for m in ds.data_vars}
    for k, m in enumerate(floats):
        ax = row[k]
        v = values[m].astype(float)
        v = v[np.isfinite(v)]
        if m in log_metrics:
            v = np.log10(np.abs(v[v != 0]))
            label = f"log10 {m}"
        else:
            label = m
        if v.size:
            ax.hist(v, bins=60)
        ax.set_title(label, fontsize=9)
        ax.set_ylabel("postures")
    if "feasible" in values:
        ax = row[len(floats)]
        frac = float(values["feasible"].mean()) if values["feasible"].size else float("nan")
        ax.bar(["feasible", "not"], [frac, 1.0 - frac], color=["tab:green", "tab:red"])
        ax.set_ylim(0, 1)
        ax.set_title(f"feasible fraction {frac:.3f}", fontsize=9)
    for r in axs:
        for ax in r:
            if not ax.has_data():
                ax.axis("off")
    fig.suptitle(title or f"workspace sweep: {ds.sizes['posture']} postures", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return fig


def main(argv: Optional[List[str]] = None) -> int:
    """``kinestat sweep``: see ``kinestat sweep --help``."""
    from ._sweep_cli import run_sweep

    return run_sweep(argv)
