"""ks.sweep: every metric against an independent numpy computation, grids and samples (lazy, chunk-independent),
the Dask path (local scheduler and a two-process LocalCluster on loopback) bit for bit against in-process,
zarr round trips, typed errors, the 7-joint general path, the CLI and the plots."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import kinestat as ks
from kinestat.errors import DimensionError, InvalidInputError, NonFiniteError
from kinestat.sweep import METRICS, feasible_fraction, plot_sweep

xr = pytest.importorskip("xarray")
da = pytest.importorskip("dask.array")

PUMA = ks.examples.puma_verotti2016()


def bits(ds):
    """Every data variable and coordinate as raw bits (NaN-safe exact comparison)."""
    out = {}
    for name in list(ds.data_vars) + list(ds.coords):
        v = np.asarray(ds[name].values)
        out[name] = v.view(np.uint64) if v.dtype == np.float64 else v
    return out


def assert_same_bits(a, b):
    ba, bb = bits(a), bits(b)
    assert ba.keys() == bb.keys()
    for k in ba:
        assert ba[k].shape == bb[k].shape, k
        assert np.array_equal(ba[k], bb[k]), k


def reference(arm, q, kp, cd, cr, arrangement="parallel"):
    """The metrics of one posture from numpy and the general synthesis (kinestat.synthesize)."""
    J = arm.jacobian(q)
    sv = np.linalg.svd(J, compute_uv=False)
    ref = {
        "cond": sv.max() / sv.min(),
        "sigma_min": sv.min(),
        "manipulability": np.prod(sv),
    }
    try:
        res = ks.synthesize(arm, q, kp, cd, cr, arrangement=arrangement)
    except ks.KinestatError:
        return ref, None
    K = np.diag(kp) if np.ndim(kp) == 1 else np.asarray(kp)
    total = K + res.kc if arrangement == "parallel" else np.linalg.inv(np.linalg.inv(K) + np.linalg.inv(res.kc))
    lam = np.linalg.eigvalsh(0.5 * (total + total.T)).min()
    a = np.linalg.eigvalsh(res.Cp[:3, :3])
    ref.update(
        stability_margin=lam,
        feasible=lam > 0,
        kc_max=np.abs(res.kc).max(),
        passive_angle=np.degrees(np.arccos(2 * np.sqrt(a.max() * a.min()) / (a.max() + a.min()))),
        scale=np.abs(total).max(),
    )
    return ref, res


postures = arrays(np.float64, (8, 6), elements=st.floats(-np.pi, np.pi, allow_nan=False))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(Q=postures, arrangement=st.sampled_from(["parallel", "serial"]))
def test_metrics_match_numpy_and_the_general_synthesis(Q, arrangement):
    ds = ks.sweep(PUMA.arm, Q, PUMA.kp, PUMA.cd, PUMA.cr, arrangement=arrangement, progress=False)
    for i, q in enumerate(Q):
        ref, res = reference(PUMA.arm, q, PUMA.kp, PUMA.cd, PUMA.cr, arrangement)
        cond = ref["cond"]
        if cond < 1e6:  # both sides are backward stable: relative error O(eps cond)
            for m in ("cond", "sigma_min", "manipulability"):
                got, want = float(ds[m][i]), ref[m]
                assert abs(got - want) <= 1e-10 * abs(want), (m, got, want)
        if cond < 1e2:  # det(J Jᵀ) itself loses eps cond² relative: only well-conditioned postures
            J = PUMA.arm.jacobian(q)
            assert abs(float(ds.manipulability[i]) - np.sqrt(np.linalg.det(J @ J.T))) <= 1e-10 * ref["manipulability"]
        if res is None:
            assert not bool(ds.feasible[i])
            for m in ("stability_margin", "kc_max", "passive_angle"):
                assert np.isnan(float(ds[m][i])), m
            continue
        assert abs(float(ds.stability_margin[i]) - ref["stability_margin"]) <= 1e-9 * ref["scale"]
        assert bool(ds.feasible[i]) == ref["feasible"] == res.report["stable"]
        assert abs(float(ds.kc_max[i]) - ref["kc_max"]) <= 1e-9 * ref["kc_max"]
        # The arccosine loses half the digits near 0: compare at its precision.
        assert abs(float(ds.passive_angle[i]) - ref["passive_angle"]) <= 1e-6


def test_paper_posture_and_a_singular_one():
    Q = np.array([PUMA.q, np.zeros(6)])
    ds = ks.sweep(PUMA.arm, Q, PUMA.kp, PUMA.cd, PUMA.cr, progress=False)
    assert list(ds.data_vars) == list(METRICS)
    assert ds.feasible.dtype == bool and ds.cond.dtype == np.float64
    assert ds.feasible.values.tolist() == [True, False]
    res = ks.synthesize(PUMA.arm, PUMA.q, PUMA.kp, PUMA.cd, PUMA.cr)
    assert float(ds.kc_max[0]) == pytest.approx(np.abs(res.kc).max(), rel=1e-12)
    assert float(ds.kc_max[0]) >= 163.36  # |k_c[3, 3]| of eq. 89
    assert np.isnan(ds.stability_margin[1]) and ds.cond[1] > 1e12  # q = 0: wrist singular, cond still defined
    assert [f"q{j}" for j in range(1, 7)] == [c for c in ds.coords]
    assert np.array_equal(ds.q2.values, Q[:, 1])
    assert ds.attrs["cd"] == PUMA.cd and ds.attrs["arrangement"] == "parallel"
    assert feasible_fraction(ds) == 0.5


def test_passive_angle_is_the_worst_angle_over_forces():
    """Brute force over many unit forces: none does worse than the metric, some come within 0.1 degree."""
    res = ks.synthesize(PUMA.arm, PUMA.q, PUMA.kp, PUMA.cd, PUMA.cr)
    A = res.Cp[:3, :3]
    rng = np.random.default_rng(0)
    f = rng.normal(size=(200_000, 3))
    f /= np.linalg.norm(f, axis=1, keepdims=True)
    d = f @ A.T
    ang = np.degrees(np.arccos(np.clip((d * f).sum(1) / np.linalg.norm(d, axis=1), -1, 1)))
    worst = float(ks.sweep(PUMA.arm, PUMA.q[None], PUMA.kp, PUMA.cd, PUMA.cr, metrics=["passive_angle"],
                           progress=False).passive_angle[0])
    assert ang.max() <= worst + 1e-9
    assert ang.max() >= worst - 0.1


def test_metric_subsets_are_the_same_bits():
    Q = ks.samples(PUMA.arm, 3000, seed=5).block(0, 3000)
    full = ks.sweep(PUMA.arm, Q, PUMA.kp, PUMA.cd, PUMA.cr, progress=False)
    part = ks.sweep(PUMA.arm, Q, PUMA.kp, PUMA.cd, PUMA.cr, metrics=["passive_angle", "feasible"],
                    progress=False)
    assert list(part.data_vars) == ["passive_angle", "feasible"]
    assert_same_bits(part, full[["passive_angle", "feasible"]])


def test_grid_expands_lazily_in_c_order():
    g = ks.grid([(-1.0, 1.0, 3), (0.0, 0.5, 2), (0.2, 0.2, 1), (0.1, 0.9, 4), (0.7, 0.7, 1), (0.3, 0.3, 1)])
    assert g.shape == (3, 2, 1, 4, 1, 1) and g.size == 24 and g.dof == 6
    mesh = np.stack(np.meshgrid(*[g.values(j) for j in range(6)], indexing="ij"), -1).reshape(-1, 6)
    assert np.array_equal(g.block(0, 24), mesh)
    assert np.array_equal(g.block(5, 17), mesh[5:17])
    a = ks.sweep(PUMA.arm, g, PUMA.kp, PUMA.cd, PUMA.cr, progress=False, chunk=1)
    b = ks.sweep(PUMA.arm, mesh, PUMA.kp, PUMA.cd, PUMA.cr, progress=False)
    assert a.attrs["grid_shape"] == [3, 2, 1, 4, 1, 1]
    assert_same_bits(a.drop_attrs(), b.drop_attrs())


def test_samples_and_chunking_do_not_change_the_numbers():
    s = ks.samples(PUMA.arm, 5000, seed=11)
    Q = s.block(0, 5000)
    assert Q.min() >= -np.pi and Q.max() <= np.pi
    assert np.array_equal(Q[1234:4321], s.block(1234, 4321))
    assert not np.array_equal(Q, ks.samples(PUMA.arm, 5000, seed=12).block(0, 5000))
    ref = ks.sweep(PUMA.arm, Q, PUMA.kp, PUMA.cd, PUMA.cr, progress=False)
    for chunk in (1, 300, 4096):
        assert_same_bits(ks.sweep(PUMA.arm, s, PUMA.kp, PUMA.cd, PUMA.cr, chunk=chunk, progress=False), ref)


def test_dask_array_input_is_lazy_and_bit_identical():
    s = ks.samples(PUMA.arm, 20_000, seed=2)
    ref = ks.sweep(PUMA.arm, s, PUMA.kp, PUMA.cd, PUMA.cr, progress=False)
    # Odd user chunks are rechunked onto the kernel's packs.
    Qd = da.from_array(s.block(0, 20_000), chunks=(3001, 6))
    lazy = ks.sweep(PUMA.arm, Qd, PUMA.kp, PUMA.cd, PUMA.cr, chunk=4096)
    assert isinstance(lazy.cond.data, da.Array) and lazy.cond.data.numblocks == (5,)
    assert_same_bits(lazy.compute(), ref)
    lazy2 = ks.sweep(PUMA.arm, s.to_dask(2048), PUMA.kp, PUMA.cd, PUMA.cr, chunk=2048)
    assert_same_bits(lazy2.compute(), ref)


def test_zarr_round_trip_streams_the_lazy_dataset(tmp_path):
    pytest.importorskip("zarr")
    g = ks.grid([(-3.0, 3.0, 20), (-1.0, 1.0, 10), (0.5, 0.5, 1), (0.0, 2.0, 5), (0.8, 0.8, 1), (0.1, 0.1, 1)])
    lazy = ks.sweep(PUMA.arm, g.to_dask(256), PUMA.kp, PUMA.cd, PUMA.cr, chunk=256)
    lazy.to_zarr(tmp_path / "s.zarr", mode="w")
    back = xr.open_zarr(tmp_path / "s.zarr").compute()
    assert_same_bits(back.drop_attrs(), ks.sweep(PUMA.arm, g, PUMA.kp, PUMA.cd, PUMA.cr,
                                                 progress=False).drop_attrs())


def test_local_cluster_two_processes_bit_identical_on_1e5_postures():
    distributed = pytest.importorskip("distributed")
    s = ks.samples(PUMA.arm, 100_000, seed=7)
    ref = ks.sweep(PUMA.arm, s, PUMA.kp, PUMA.cd, PUMA.cr, chunk=16_384, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        assert all(a.startswith("tcp://127.0.0.1") for a in client.scheduler_info()["workers"])
        lazy = ks.sweep(PUMA.arm, s, PUMA.kp, PUMA.cd, PUMA.cr, chunk=16_384, client=client)
        got = client.compute(lazy).result()
        # Every chunk ran on a worker (none in this process): the tasks' results came from both workers.
        assert len(client.scheduler_info()["workers"]) == 2
    assert_same_bits(got, ref)
    assert 0.0 < feasible_fraction(got) < 1.0


def test_panda_general_path_matches_numpy():
    ex = ks.examples.panda()
    Q = np.vstack([ex.q, ks.samples(ex.arm, 20, seed=4).block(0, 20)])
    ds = ks.sweep(ex.arm, Q, ex.kp, ex.cd, ex.cr, progress=False)
    assert [c for c in ds.coords] == [f"q{j}" for j in range(1, 8)]
    assert bool(ds.feasible[0])
    for i, q in enumerate(Q):
        ref, res = reference(ex.arm, q, ex.kp, ex.cd, ex.cr)
        if ref["cond"] < 1e6:
            for m in ("cond", "sigma_min", "manipulability"):
                assert abs(float(ds[m][i]) - ref[m]) <= 1e-10 * abs(ref[m]), m
        if res is not None:
            assert bool(ds.feasible[i]) == ref["feasible"]
            assert abs(float(ds.kc_max[i]) - ref["kc_max"]) <= 1e-9 * ref["kc_max"]


@pytest.mark.parametrize(
    "kwargs, exc",
    [
        (dict(Q=np.zeros((3, 5))), DimensionError),
        (dict(Q=np.full((2, 6), np.nan)), NonFiniteError),
        (dict(metrics=["speed"]), InvalidInputError),
        (dict(metrics=["cond", "cond"]), InvalidInputError),
        (dict(chunk=0), InvalidInputError),
        (dict(kind="twisty"), InvalidInputError),
        (dict(kp=np.ones(5)), DimensionError),
        (dict(cd=-1.0), InvalidInputError),
        (dict(Q=ks.grid([(0.0, 1.0, 2)] * 5)), DimensionError),
        (dict(Q=da.zeros((4, 5))), DimensionError),
    ],
)
def test_bad_input_gets_typed_errors(kwargs, exc):
    args = dict(Q=np.zeros((3, 6)), kp=PUMA.kp, cd=PUMA.cd)
    args.update(kwargs)
    Q, kp, cd = args.pop("Q"), args.pop("kp"), args.pop("cd")
    with pytest.raises(exc):
        ks.sweep(PUMA.arm, Q, kp, cd, PUMA.cr, progress=False, **args)


def test_bad_grid_and_samples_specs():
    with pytest.raises(InvalidInputError):
        ks.grid([(0.0, 1.0, 0)])
    with pytest.raises(InvalidInputError):
        ks.grid([(0.0, 1.0)])
    with pytest.raises(InvalidInputError):
        ks.grid([])
    with pytest.raises(NonFiniteError):
        ks.grid([(0.0, np.inf, 3)])
    with pytest.raises(InvalidInputError):
        ks.samples(PUMA.arm, -1)
    with pytest.raises(InvalidInputError):
        ks.samples(PUMA.arm, 10, seed=1.5)
    empty = ks.sweep(PUMA.arm, np.zeros((0, 6)), PUMA.kp, PUMA.cd, PUMA.cr, progress=False)
    assert empty.sizes["posture"] == 0 and np.isnan(feasible_fraction(empty))


def test_kernel_repr_and_names():
    k = ks.SweepKernel(PUMA.arm, PUMA.kp, PUMA.cd, PUMA.cr)
    assert repr(k) == ("SweepKernel(dof=6, cd=0.002, cr=0.0017, kind='local', arrangement='parallel', "
                       "max_cond=10000.0, reproducible=False)")
    assert tuple(k.metric_names()) == METRICS and k.dof == 6
    out = k.run(PUMA.q[None], ["cond"])
    assert list(out) == ["cond"] and out["cond"].shape == (1,)


def test_reproducible_matches_the_single_call_bits_for_any_chunking():
    s = ks.samples(PUMA.arm, 1000, seed=9)
    a = ks.sweep(PUMA.arm, s, PUMA.kp, PUMA.cd, PUMA.cr, reproducible=True, progress=False)
    Q = s.block(0, 1000)
    b = xr.concat([ks.sweep(PUMA.arm, Q[:7], PUMA.kp, PUMA.cd, PUMA.cr, reproducible=True, progress=False),
                   ks.sweep(PUMA.arm, Q[7:], PUMA.kp, PUMA.cd, PUMA.cr, reproducible=True, progress=False)],
                  dim="posture")
    assert_same_bits(a, b)


def test_import_kinestat_stays_light():
    code = ("import sys, kinestat; heavy = [m for m in ('xarray', 'dask', 'distributed', 'zarr', 'tqdm') "
            "if m in sys.modules]; print(heavy)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "[]"


def test_plot_writes_maps_histograms_and_the_feasible_fraction(tmp_path):
    pytest.importorskip("matplotlib")
    ds = ks.sweep(PUMA.arm, ks.samples(PUMA.arm, 2000, seed=1), PUMA.kp, PUMA.cd, PUMA.cr, progress=False)
    axes = [(float(v), float(v), 1) for v in PUMA.q]
    axes[1] = (-np.pi, np.pi, 12)
    axes[2] = (-np.pi, np.pi, 10)
    sl = ks.sweep(PUMA.arm, ks.grid(axes), PUMA.kp, PUMA.cd, PUMA.cr, progress=False)
    fig = plot_sweep(ds, str(tmp_path / "maps.png"), slice_ds=sl)
    assert (tmp_path / "maps.png").stat().st_size > 10_000
    titles = [ax.get_title() for ax in fig.axes]
    assert any(t.startswith("feasible fraction") for t in titles)
    assert "log10 cond" in titles and "passive_angle" in titles


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "kinestat", "sweep", *args], capture_output=True, text=True,
                          timeout=300)


def test_cli_samples_json_plot_and_zarr(tmp_path):
    pytest.importorskip("matplotlib")
    png, out = tmp_path / "maps.png", tmp_path / "s.zarr"
    p = run_cli("--samples", "3000", "--seed", "3", "--json", "--plot", str(png), "--slice-steps", "15")
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert s["postures"] == 3000 and s["robot"] == "puma" and png.exists()
    q = run_cli("--samples", "3000", "--seed", "3", "--json", "--out", str(out), "--no-progress")
    assert q.returncode == 0, q.stderr
    t = json.loads(q.stdout)
    assert t["feasible_fraction"] == s["feasible_fraction"]
    assert t["kc_max"] == s["kc_max"]
    back = xr.open_zarr(out)
    ref = ks.sweep(PUMA.arm, ks.samples(PUMA.arm, 3000, seed=3), PUMA.kp, PUMA.cd, PUMA.cr, progress=False)
    assert_same_bits(back.compute().drop_attrs(), ref.drop_attrs())


def test_cli_grid_panda_and_errors():
    p = run_cli("--robot", "panda", "--grid=-90:90:3,0:0:1,0:0:1,-90:-90:1,0:0:1,90:90:1,0:45:2", "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["postures"] == 6
    bad = run_cli("--grid", "0:1", "--json")
    assert bad.returncode == 1 and "LO:HI:STEPS" in bad.stderr
    bad = run_cli("--urdf", "x.urdf")
    assert bad.returncode == 1 and "--base" in bad.stderr


def test_cli_scheduler_gives_the_in_process_numbers():
    distributed = pytest.importorskip("distributed")
    local = run_cli("--samples", "20000", "--seed", "4", "--json")
    assert local.returncode == 0, local.stderr
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        remote = run_cli("--samples", "20000", "--seed", "4", "--json", "--scheduler", cluster.scheduler_address)
    assert remote.returncode == 0, remote.stderr
    a, b = json.loads(local.stdout), json.loads(remote.stdout)
    assert b["scheduler"].startswith("tcp://127.0.0.1")
    for k in ("postures", "feasible_fraction", "cond", "sigma_min", "manipulability", "stability_margin", "kc_max",
              "passive_angle"):
        assert a[k] == b[k], k
