"""Stiffness from measurements (kinestat.identify): the Cartesian SPD fit, joint-stiffness calibration on data
from the equilibrium solver and from MuJoCo, robust fitting, posture design, the CSV and the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import kinestat as ks
from kinestat import identify
from kinestat.errors import DimensionError, InvalidInputError, NonFiniteError, SingularMatrixError


def _noisy(D: np.ndarray, noise: float, rng: np.random.Generator) -> np.ndarray:
    """Gaussian noise of ``noise`` × the RMS deflection of each kind (translation, rotation)."""
    out = D.copy()
    for c0 in (0, 3):
        scale = noise * np.sqrt(np.mean(np.sum(D[:, c0:c0 + 3] ** 2, axis=1)))
        out[:, c0:c0 + 3] += scale * rng.standard_normal((len(D), 3))
    return out


def _triads(rng: np.random.Generator, count: int) -> np.ndarray:
    """``count`` random orthonormal triads of load directions, (count, 3, 3)."""
    out = np.empty((count, 3, 3))
    for i in range(count):
        q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
        out[i] = q.T
    return out


def _tool(ex):
    """A calibration lever off the flange (PUMA 0.3 m, Panda 0.25 m), which loads the wrist joints: at the PUMA's
    flange the wrist joints' standard errors are about 1 % at this noise, and the Panda's flange lies on joint 7's
    axis, where forces never load that joint."""
    return [0.3, 0.0, 0.1] if ex.arm.dof == 6 else [0.25, 0.0, 0.05]


def _equilibrium_data(ex, postures: int, force: float, seed: int):
    rng = np.random.default_rng(seed)
    Q = rng.uniform(-2.5, 2.5, size=(postures, ex.arm.dof))
    Ws, Ds = [], []
    for q, triad in zip(Q, _triads(rng, postures)):
        W, D = identify.simulate_measurements(ex.arm, ex.kp, [q], force=force, directions=triad,
                                              tool_point=_tool(ex))
        Ws.append(W)
        Ds.append(D)
    return np.repeat(Q, 3, axis=0), np.vstack(Ws), np.vstack(Ds), rng


def _assert_recovered(fit, kp, tol, sigmas=3.0):
    rel = np.abs(fit.k / kp - 1.0)
    z = np.abs(fit.k - kp) / fit.stderr
    assert np.all(rel < tol), (rel, fit)
    if sigmas:
        assert np.all(z < sigmas), (z, fit)


# ---------------------------------------------------------------------------------------------------------
# Joint stiffness from the project's equilibrium solver: 50 postures, 3 load directions, 1 % noise
# ---------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name, force", [("puma", 0.1), ("panda", 1.0)])
def test_joint_stiffness_from_equilibrium(name, force):
    ex = ks.examples.by_name(name)
    Q, W, D, rng = _equilibrium_data(ex, 50, force, seed=1)
    fit = ks.identify_joint_stiffness(ex.arm, Q, W, _noisy(D, 0.01, rng), tool_point=_tool(ex))
    _assert_recovered(fit, ex.kp, 0.01)
    assert fit.k.shape == fit.stderr.shape == (ex.arm.dof,)
    assert np.all(fit.weights == 1.0) and np.isfinite(fit.cond) and fit.cond >= 1.0
    # The identified springs feed straight into the synthesis.
    res = ks.synthesize(ex.arm, ex.q, fit.k, ex.cd, ex.cr)
    assert res is not None


@pytest.mark.parametrize("name, force", [("puma", 0.1), ("panda", 1.0)])
def test_robust_fit_with_five_percent_outliers(name, force):
    ex = ks.examples.by_name(name)
    Q, W, D, rng = _equilibrium_data(ex, 50, force, seed=2)
    D = _noisy(D, 0.01, rng)
    bad = rng.choice(len(D), size=len(D) // 20, replace=False)
    D[bad] *= 10.0
    robust = ks.identify_joint_stiffness(ex.arm, Q, W, D, tool_point=_tool(ex), robust=True)
    _assert_recovered(robust, ex.kp, 0.02, sigmas=0.0)
    assert np.all(robust.weights[bad] < 0.1)
    plain = ks.identify_joint_stiffness(ex.arm, Q, W, D, tool_point=_tool(ex))
    assert np.max(np.abs(plain.k / ex.kp - 1.0)) > 0.02


def test_heavy_loads_need_loaded_model():
    ex = ks.examples.puma_verotti2016()
    Q, W, D, rng = _equilibrium_data(ex, 50, 40.0, seed=3)
    D = _noisy(D, 0.01, rng)
    linear = ks.identify_joint_stiffness(ex.arm, Q, W, D, tool_point=_tool(ex))
    assert np.max(np.abs(linear.k / ex.kp - 1.0)) > 0.02
    loaded = ks.identify_joint_stiffness(ex.arm, Q, W, D, tool_point=_tool(ex), loaded=True)
    _assert_recovered(loaded, ex.kp, 0.01)


def test_position_only_tracker():
    ex = ks.examples.puma_verotti2016()
    Q, W, D, rng = _equilibrium_data(ex, 50, 0.1, seed=4)
    D = _noisy(D, 0.01, rng)
    D[:, 3:] = 0.0
    fit = ks.identify_joint_stiffness(ex.arm, Q, W, D, tool_point=_tool(ex))
    _assert_recovered(fit, ex.kp, 0.02)
    assert fit.residual_rms[1] == 0.0


# ---------------------------------------------------------------------------------------------------------
# Joint stiffness from MuJoCo (kinestat.sim): joint springs k_p, dead loads at the tool, settled holds
# ---------------------------------------------------------------------------------------------------------


def _mujoco_data(ex, postures: int, force: float, seed: int, mass: float, damping: float):
    sim = pytest.importorskip("kinestat.sim")
    pytest.importorskip("mujoco")
    rng = np.random.default_rng(seed)
    Q = rng.uniform(-2.0, 2.0, size=(postures, ex.arm.dof))
    ramp, hold, pause = 0.03, 0.15, 0.02
    Ws, Ds = [], []
    for q, triad in zip(Q, _triads(rng, postures)):
        loads, t = [], pause
        for axis, u in enumerate(triad):
            w = tuple(float(x) for x in np.concatenate([force * u, np.zeros(3)]))
            loads.append(sim.Load(f"F{axis}", w, t, ramp, hold))
            t += 2 * ramp + hold + pause
        seq = sim.LoadSequence(tuple(loads), t)
        # Light links and about critical joint damping: each hold settles within a few periods.
        r = sim.simulate(ex.arm, q, ex.kp, sequence=seq, tool_point=_tool(ex),
                         link_masses=np.full(ex.arm.dof, mass), damping_factor=damping, stride=5)
        for load in seq.loads:
            d, th = r.window_mean(*load.hold_window)
            Ws.append(np.asarray(load.wrench))
            Ds.append(np.concatenate([d, th]))
    return np.repeat(Q, 3, axis=0), np.array(Ws), np.array(Ds), rng


@pytest.mark.parametrize("name, force, mass, damping", [("puma", 0.2, 0.01, 0.01), ("panda", 2.0, 0.05, 0.003)])
def test_joint_stiffness_from_mujoco(name, force, mass, damping):
    ex = ks.examples.by_name(name)
    Q, W, D, rng = _mujoco_data(ex, 50, force, seed=5, mass=mass, damping=damping)
    fit = ks.identify_joint_stiffness(ex.arm, Q, W, _noisy(D, 0.01, rng), tool_point=_tool(ex))
    _assert_recovered(fit, ex.kp, 0.01)


# ---------------------------------------------------------------------------------------------------------
# Cartesian stiffness
# ---------------------------------------------------------------------------------------------------------


def _spd(rng: np.random.Generator) -> np.ndarray:
    a = rng.standard_normal((6, 6))
    k = a @ a.T + 0.5 * np.eye(6)
    s = np.array([1e2, 1e2, 1e2, 1.0, 1.0, 1.0])
    return k * np.outer(s, s)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), m=st.integers(10, 40))
def test_fit_stiffness_exact(seed, m):
    rng = np.random.default_rng(seed)
    K = _spd(rng)
    D = rng.standard_normal((m, 6)) * 1e-3
    fit = ks.fit_stiffness(D, D @ K.T, point=[0.1, 0.0, 0.2])
    assert np.linalg.norm(fit.K - K) <= 1e-9 * np.linalg.norm(K)
    assert (fit.warning is None) == (fit.excitation.min() > 1e-3) and not fit.constrained
    assert np.allclose(fit.point, [0.1, 0.0, 0.2])


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), length=st.sampled_from([1e-3, 1e3, 0.0254]),
       force=st.sampled_from([1e-3, 1e3, 4.448]))
def test_fit_stiffness_units(seed, length, force):
    """Data in mm/kN give the same stiffness in those units (a congruence), noise or not."""
    rng = np.random.default_rng(seed)
    K = _spd(rng)
    D = rng.standard_normal((20, 6)) * 1e-3
    W = D @ K.T + rng.standard_normal((20, 6)) * 0.05
    base = ks.fit_stiffness(D, W)
    sd = np.array([length] * 3 + [1.0] * 3)
    sw = force * np.array([1.0] * 3 + [length] * 3)
    scaled = ks.fit_stiffness(D * sd, W * sw)
    expect = base.K * np.outer(sw, 1.0 / sd)
    # Exact (rounding) when the constraint is inactive; to the projected-gradient accuracy (about 1e-9
    # relative, see fit_stiffness) when active.
    tol = 1e-7 if base.constrained else 1e-9
    assert np.linalg.norm(scaled.K - expect) <= tol * np.linalg.norm(expect)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), dropped=st.integers(0, 4), negate=st.booleans())
def test_fit_stiffness_always_spd(seed, dropped, negate):
    rng = np.random.default_rng(seed)
    D = rng.standard_normal((12, 6)) * 1e-3
    if dropped:
        D[:, 6 - dropped:] = 0.0
    W = rng.standard_normal((12, 6)) if not negate else -D @ np.diag([1e4] * 3 + [10.0] * 3)
    fit = ks.fit_stiffness(D, W)
    assert np.allclose(fit.K, fit.K.T, rtol=0, atol=1e-12 * np.abs(fit.K).max())
    np.linalg.cholesky(fit.K)  # positive definite
    if dropped:
        assert isinstance(fit.warning, identify.ExcitationWarning)
        assert fit.warning.rank <= 6 - dropped
        assert fit.warning.directions.shape == (6 - fit.warning.rank, 6)


def test_fit_stiffness_rank_deficient_keeps_what_the_data_say():
    rng = np.random.default_rng(7)
    K = _spd(rng)
    D = rng.standard_normal((30, 6)) * 1e-3
    D[:, 5] = 0.0  # never rotated about z
    fit = ks.fit_stiffness(D, D @ K.T)
    assert fit.warning is not None and fit.warning.rank == 5
    # Everything the data touch is exact; the unexcited diagonal entry is the least that keeps K SPD.
    assert np.allclose(fit.K[:, :5], K[:, :5], rtol=1e-9, atol=1e-9 * np.abs(K).max())
    np.linalg.cholesky(fit.K)
    assert np.isinf(fit.stderr[5, 5])
    assert "weak directions=1" in repr(fit.warning)


def test_fit_stiffness_noise_and_standard_errors():
    rng = np.random.default_rng(8)
    K = _spd(rng)
    D = rng.standard_normal((400, 6)) * 1e-3
    W = D @ K.T
    # 1 % of the RMS force on the force components, of the RMS moment on the moment components.
    noise = 0.01 * np.repeat([np.sqrt(np.mean(W[:, :3] ** 2)), np.sqrt(np.mean(W[:, 3:] ** 2))], 3)
    fit = ks.fit_stiffness(D, W + noise * rng.standard_normal(W.shape))
    z = np.abs(fit.K - K) / fit.stderr
    assert np.mean(z < 3.0) > 0.97
    assert np.all(fit.residual_rms > 0)


def test_fit_stiffness_errors():
    D = np.ones((10, 6)) * 1e-3
    with pytest.raises(DimensionError):
        ks.fit_stiffness(D, np.ones((10, 5)))
    with pytest.raises(DimensionError):
        ks.fit_stiffness(D, np.ones((9, 6)))
    W = np.ones((10, 6))
    W[0, 0] = np.nan
    with pytest.raises(NonFiniteError):
        ks.fit_stiffness(D, W)
    with pytest.raises(InvalidInputError) as e:
        ks.fit_stiffness(D[:3], np.ones((3, 6)))
    assert e.value.kind == "TooFewMeasurements"
    with pytest.raises(InvalidInputError):
        ks.fit_stiffness(np.zeros((10, 6)), np.zeros((10, 6)))


def test_joint_fit_errors():
    ex = ks.examples.puma_verotti2016()
    Q, W, D, _ = _equilibrium_data(ex, 3, 0.1, seed=9)
    with pytest.raises(DimensionError):
        ks.identify_joint_stiffness(ex.arm, Q[:, :5], W, D)
    bad = D.copy()
    bad[0, 0] = np.inf
    with pytest.raises(NonFiniteError):
        ks.identify_joint_stiffness(ex.arm, Q, W, bad)
    with pytest.raises(InvalidInputError) as e:
        ks.identify_joint_stiffness(ex.arm, Q, W, -D)
    assert e.value.kind == "NonPositiveCompliance"
    with pytest.raises(InvalidInputError):
        ks.identify_joint_stiffness(ex.arm, Q, W, np.zeros_like(D))
    # One posture, loads that never move the wrist joints: the joints are not separated.
    with pytest.raises(SingularMatrixError) as e:
        ks.identify_joint_stiffness(ex.arm, Q[:1], np.zeros((1, 6)), D[:1])
    assert e.value.kind == "NotIdentifiable"
    with pytest.raises(InvalidInputError):
        ks.identify_joint_stiffness(ex.arm, Q, W, D, huber_threshold=-1.0)


# ---------------------------------------------------------------------------------------------------------
# Experiment design
# ---------------------------------------------------------------------------------------------------------


def test_design_postures_beats_random_choice():
    """A tracker with fixed noise (1 µm, 1.5 µrad): 20 D-optimal postures of 200 give smaller standard errors
    (product over the joints: the confidence volume) than 20 random ones."""
    ex = ks.examples.puma_verotti2016()
    rng = np.random.default_rng(10)
    cands = rng.uniform(-2.5, 2.5, size=(200, 6))
    sigma = np.array([1e-6] * 3 + [1.5e-6] * 3)
    design = ks.design_postures(ex.arm, cands, 20, tool_point=_tool(ex), angular_weight=1e-6 / 1.5e-6)
    assert len(set(design.indices)) == 20
    assert np.all(np.diff(design.log_det) > 0)
    # With nominal stiffnesses the rows are weighted as the fit weighs them: a valid design too.
    assert len(ks.design_postures(ex.arm, cands, 5, tool_point=_tool(ex), k=ex.kp).indices) == 5

    def stderr_of(postures, seed):
        Q, Ws, Ds = np.repeat(postures, 3, axis=0), [], []
        for q in postures:
            W, D = identify.simulate_measurements(ex.arm, ex.kp, [q], force=0.1, tool_point=_tool(ex))
            Ws.append(W)
            Ds.append(D)
        D = np.vstack(Ds) + sigma * np.random.default_rng(seed).standard_normal((len(Q), 6))
        return ks.identify_joint_stiffness(ex.arm, Q, np.vstack(Ws), D, tool_point=_tool(ex)).stderr / ex.kp

    designed = np.sum(np.log(stderr_of(cands[design.indices], 11)))
    for trial in range(5):
        random = np.sum(np.log(stderr_of(cands[rng.choice(200, size=20, replace=False)], 12 + trial)))
        assert designed < random, (trial, designed, random)


def test_design_postures_errors():
    ex = ks.examples.puma_verotti2016()
    cands = np.zeros((5, 6))
    with pytest.raises(InvalidInputError):
        ks.design_postures(ex.arm, cands, 0)
    with pytest.raises(InvalidInputError):
        ks.design_postures(ex.arm, cands, 6)
    with pytest.raises(DimensionError):
        ks.design_postures(ex.arm, np.zeros((5, 5)), 2)
    with pytest.raises(InvalidInputError):
        ks.design_postures(ex.arm, cands, 2, angular_weight=-1.0)


# ---------------------------------------------------------------------------------------------------------
# CSV and command line
# ---------------------------------------------------------------------------------------------------------


def test_csv_round_trip_and_cli(tmp_path, capsys):
    ex = ks.examples.puma_verotti2016()
    Q, W, D, rng = _equilibrium_data(ex, 30, 0.1, seed=12)
    D = _noisy(D, 0.01, rng)
    path = str(tmp_path / "measurements.csv")
    identify.save_measurements(path, Q, W, D)
    Q2, W2, D2 = identify.load_measurements(path, 6)
    assert np.array_equal(Q, Q2) and np.array_equal(W, W2) and np.array_equal(D, D2)
    from kinestat.cli import main

    assert main(["identify", path, "--robot", "puma", "--tool-point", "0.3", "0", "0.1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert np.allclose(out["k"], ex.kp, rtol=0.02)
    assert len(out["stderr"]) == 6 and out["measurements"] == 90
    assert main(["identify", path, "--robot", "puma", "--tool-point", "0.3", "0", "0.1"]) == 0
    text = capsys.readouterr().out
    assert "k (N m/rad)" in text and "stderr" in text


def test_csv_errors(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("q1,q2\n0,0\n")
    with pytest.raises(InvalidInputError) as e:
        identify.load_measurements(str(path), 2)
    assert "missing columns" in str(e.value)
    path.write_text("q1,fx,fy,fz,mx,my,mz,dx,dy,dz\n0,1,0,0,0,0,0,x,0,0\n")
    with pytest.raises(InvalidInputError):
        identify.load_measurements(str(path), 1)


def test_cli_help_documents_columns(capsys):
    with pytest.raises(SystemExit):
        identify.main(["--help"])
    assert "fx fy fz" in capsys.readouterr().out
