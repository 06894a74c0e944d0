"""Stiffness under load: the kinematic Hessian (finite differences, Pinocchio), the loaded tangent stiffness
(against the nonlinear equilibrium), and the load-aware synthesis on the PUMA of Verotti et al. 2016 §11 at a
50 N preload (the nonlinear equilibrium and MuJoCo)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import kinestat as ks
from kinestat import preload

from conftest import PUMA_URDF

PUSH = np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def puma() -> ks.examples.RobotExample:
    return ks.examples.puma_verotti2016()


def fd_hessian(arm: ks.SerialChain, q: np.ndarray, tool_point=None, h: float = 1e-5) -> np.ndarray:
    n = q.size
    out = np.zeros((6, n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        out[:, :, j] = (arm.jacobian(q + e, tool_point) - arm.jacobian(q - e, tool_point)) / (2 * h)
    return out


def rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / max(1.0, np.abs(b).max()))


postures = st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6).map(np.array)


# ---------------------------------------------------------------- the kinematic Hessian


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(q=postures, p=st.lists(st.floats(-0.2, 0.2), min_size=3, max_size=3).map(np.array))
def test_hessian_matches_central_differences(puma, q, p):
    H = puma.arm.hessian(q, tool_point=p)
    assert H.shape == (6, 6, 6) and H.dtype == np.float64
    assert rel(H, fd_hessian(puma.arm, q, p)) <= 1e-7


def test_hessian_of_a_prismatic_chain_and_a_redundant_arm():
    arm = ks.SerialChain.from_dh([0.1, 0.2, 0.3], [0.4, 0.0, 0.2], [0.3, -0.7, 0.2],
                                 joint_types=["prismatic", "revolute", "prismatic"])
    q = np.array([0.2, 0.9, 0.1])
    H = arm.hessian(q)
    assert rel(H, fd_hessian(arm, q)) <= 1e-7
    assert np.all(H[:, :, 0] == 0.0) and np.all(H[:, 0, :] == 0.0)  # joint 0 prismatic, first in the chain
    panda = ks.examples.panda()
    q7 = panda.q + 0.1
    assert rel(panda.arm.hessian(q7), fd_hessian(panda.arm, q7)) <= 1e-7


def test_hessian_matches_pinocchio():
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(PUMA_URDF))
    data = model.createData()
    fid = model.getFrameId("tool0")
    arm = ks.SerialChain.from_urdf(PUMA_URDF, "base_link", "tool0")
    rng = np.random.default_rng(2016)
    for q in rng.uniform(-3.0, 3.0, size=(20, 6)):
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        pin.computeJointKinematicHessians(model, data, q)
        Hp = np.asarray(pin.getFrameKinematicHessian(model, data, fid, pin.LOCAL_WORLD_ALIGNED))
        # Pinocchio's Eigen tensor H(k, i, j) = dJ(k, i)/dq_j is column-major: numpy sees its axes reversed.
        Hp = np.transpose(Hp, (2, 1, 0))
        assert rel(arm.hessian(q), Hp) <= 1e-12


def test_hessian_batch_is_the_loop_and_refuses_bad_input(puma):
    Q = np.random.default_rng(3).uniform(-2, 2, size=(5, 6))
    B = puma.arm.hessian_batch(Q, tool_point=[0.0, 0.0, 0.1])
    assert B.shape == (5, 6, 6, 6)
    for q, h in zip(Q, B):
        np.testing.assert_array_equal(h, puma.arm.hessian(q, tool_point=[0.0, 0.0, 0.1]))
    assert puma.arm.hessian_batch(np.zeros((0, 6))).shape == (0, 6, 6, 6)
    with pytest.raises(ks.DimensionError):
        puma.arm.hessian(np.zeros(5))
    with pytest.raises(ks.DimensionError):
        puma.arm.hessian_batch(np.zeros((2, 5)))
    with pytest.raises(ks.NonFiniteError):
        puma.arm.hessian([np.nan] * 6)
    with pytest.raises(ks.NonFiniteError):
        puma.arm.hessian(np.zeros(6), tool_point=[np.inf, 0, 0])


# ---------------------------------------------------------------- the loaded stiffness


def test_loaded_compliance_is_the_tangent_of_the_equilibrium(puma):
    """C_w against the finite response of the nonlinear equilibrium solver: first order in the probe."""
    from kinestat import sim

    k = np.diag(puma.kp) * 3.0
    w0 = np.array([20.0, -30.0, -40.0, 3.0, -2.0, 4.0])
    q0 = preload.settle(puma.arm, puma.q, k, w0)
    C = ks.loaded_compliance(puma.arm, q0, k, w0)
    T0 = puma.arm.fk(q0)
    errs = []
    for h in (1e-2, 5e-3):
        fd = np.zeros((6, 6))
        for c in range(6):
            w = w0.copy()
            w[c] += h
            T1 = puma.arm.fk(preload.settle(puma.arm, puma.q, k, w))
            fd[:3, c] = (T1[:3, 3] - T0[:3, 3]) / h
            fd[3:, c] = sim.rotation_vector(T1[:3, :3] @ T0[:3, :3].T) / h
        errs.append(float(np.abs(fd - C).max() / np.abs(C).max()))
    assert errs[0] < 1e-3
    assert abs(errs[1] / errs[0] - 0.5) < 0.05, errs
    # Not the unloaded compliance.
    C0 = ks.loaded_compliance(puma.arm, q0, k, np.zeros(6))
    assert np.abs(C - C0).max() > 100 * errs[0] * np.abs(C).max()


def test_a_force_is_conservative_a_couple_is_not(puma):
    s = ks.loaded(puma.arm, puma.q, puma.kp, PUSH)
    assert np.allclose(s.G, s.G.T, rtol=0, atol=1e-12 * np.abs(s.G).max())
    assert s.relative_skew < 1e-12
    np.testing.assert_allclose(s.K, ks.loaded_stiffness(puma.arm, puma.q, puma.kp, PUSH))
    # n = 6: K_w = J^-T (k - G) J^-1.
    Ji = np.linalg.inv(s.J)
    np.testing.assert_allclose(s.K, Ji.T @ (np.diag(puma.kp) - s.G) @ Ji, rtol=1e-9, atol=1e-6)
    c = ks.loaded(puma.arm, puma.q, puma.kp, PUSH + [0, 0, 0, 2.0, -1.0, 0.5])
    assert c.relative_skew > 1e-6
    np.testing.assert_allclose(c.K_sym + c.K_skew, c.K)
    assert "relative_skew" in repr(c)


def test_buckling_and_other_refusals(puma):
    arm = ks.SerialChain.from_dh([0.0], [1.0], [0.0])
    with pytest.raises(ks.SingularMatrixError) as e:
        ks.loaded_stiffness(arm, [0.0], [100.0], [-100.0, 0, 0, 0, 0, 0])  # compressed by exactly k / l
    assert e.value.kind == "Buckling" and e.value.cond > 1e12
    # One joint: a compliance, but no 6x6 stiffness.
    assert ks.loaded(arm, [0.0], [100.0], [10.0, 0, 0, 0, 0, 0]).K is None
    with pytest.raises(ks.SingularMatrixError) as e:
        ks.loaded_stiffness(arm, [0.0], [100.0], [10.0, 0, 0, 0, 0, 0])
    assert e.value.kind == "NoCartesianStiffness"
    with pytest.raises(ks.DimensionError):
        ks.loaded_stiffness(puma.arm, puma.q, np.eye(5), PUSH)
    with pytest.raises(ks.DimensionError):
        ks.loaded_stiffness(puma.arm, puma.q, puma.kp, PUSH[:5])
    with pytest.raises(ks.NonFiniteError):
        ks.loaded_stiffness(puma.arm, puma.q, puma.kp, PUSH + np.nan)
    with pytest.raises(ks.InvalidInputError):
        ks.loaded_stiffness(puma.arm, puma.q, puma.kp, PUSH, max_cond=-1.0)


def test_wrench_point_refers_the_load_to_the_tool(puma):
    p = puma.arm.fk(puma.q)[:3, 3]
    o = np.zeros(3)
    # The same push written about the base origin: m_O = m_P + (P − O) × f.
    w_o = np.concatenate([PUSH[:3], np.cross(p - o, PUSH[:3])])
    np.testing.assert_allclose(
        ks.loaded_stiffness(puma.arm, puma.q, puma.kp, w_o, wrench_point=o),
        ks.loaded_stiffness(puma.arm, puma.q, puma.kp, PUSH),
        rtol=1e-9,
        atol=1e-6,
    )


def test_batches_are_the_loop(puma):
    Q = puma.q + np.random.default_rng(5).uniform(-0.2, 0.2, size=(4, 6))
    C = ks.loaded_compliance_batch(puma.arm, Q, puma.kp, PUSH)
    K = ks.loaded_stiffness_batch(puma.arm, Q, puma.kp, PUSH)
    for i, q in enumerate(Q):
        np.testing.assert_array_equal(C[i], ks.loaded_compliance(puma.arm, q, puma.kp, PUSH))
        np.testing.assert_array_equal(K[i], ks.loaded_stiffness(puma.arm, q, puma.kp, PUSH))


# ---------------------------------------------------------------- the load-aware synthesis


def test_preloaded_puma_settles_and_is_isotropic_at_50_newtons(puma):
    """50 N down, 0.2 N probes: settles at q to 1e-9 rad, angle ≤ 0.15°, ratio within 0.3 % of c_d (equilibrium)."""
    c = preload.controls(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, PUSH)
    aware = c["aware"]
    e1 = preload.isotropy_errors(puma.arm, aware["q_e"], aware["total"], PUSH, puma.cd, df=0.2)
    e2 = preload.isotropy_errors(puma.arm, aware["q_e"], aware["total"], PUSH, puma.cd, df=0.1)
    assert np.abs(e1["q"] - puma.q).max() <= 1e-9
    assert e1["angle_deg"] <= 0.15 and e1["ratio_error"] <= 3e-3
    # The tangent is exact: both errors halve with the probe.
    assert abs(e2["angle_deg"] / e1["angle_deg"] - 0.5) < 0.1
    assert abs(e2["ratio_error"] / e1["ratio_error"] - 0.5) < 0.1
    u = preload.isotropy_errors(puma.arm, c["unloaded"]["q_e"], c["unloaded"]["total"], PUSH, puma.cd, df=0.2)
    assert np.abs(u["q"] - puma.q).max() <= 1e-9
    assert u["angle_deg"] > 10 * e1["angle_deg"] and u["ratio_error"] > 10 * e1["ratio_error"]


@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
@pytest.mark.parametrize("kind", ["local", "screw-a", "screw-b"])
def test_every_kind_and_arrangement_realise_the_target_under_the_preload(puma, kind, arrangement):
    wrench = None if kind == "local" else [0.0, 0.0, -1.0, 0.0, 0.0, -0.02]
    r = ks.synthesize_preloaded(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, kind, arrangement, wrench,
                                preload=PUSH)
    assert r.target_residual < 1e-8
    np.testing.assert_allclose(r.tangent, r.unloaded.total, rtol=0, atol=1e-9 * np.abs(r.tangent).max())
    # The loaded compliance of the total, computed independently, is the target.
    C = ks.loaded_compliance(puma.arm, puma.q, r.total, r.preload)
    assert np.linalg.norm(C - r.C_target) < 1e-8 * np.linalg.norm(r.C_target)
    # q_e balances the preload at q.
    J = puma.arm.jacobian(puma.q)
    np.testing.assert_allclose(r.total @ (r.q - r.q_e), J.T @ r.preload, rtol=1e-9, atol=1e-9)
    assert (r.cc is not None) == (arrangement == "serial")
    if arrangement == "parallel":
        np.testing.assert_allclose(r.kc, r.unloaded.kc + r.G, rtol=1e-12, atol=1e-9)
    assert "PreloadedSynthesisResult" in repr(r)


def test_a_preload_couple_makes_the_control_non_conservative(puma):
    r = ks.synthesize_preloaded(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, preload=PUSH + [0, 0, 0, 2.0, 0, 0])
    assert not r.conservative and r.kc_skew_norm > 0 and r.stable
    r0 = ks.synthesize_preloaded(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, preload=np.zeros(6))
    np.testing.assert_allclose(r0.kc, r0.unloaded.kc, rtol=0, atol=1e-12 * np.abs(r0.kc).max())
    np.testing.assert_array_equal(r0.q_e, r0.q)


def test_preloaded_synthesis_refusals(puma):
    with pytest.raises(ks.SingularPostureError):
        ks.synthesize_preloaded(puma.arm, np.zeros(6), puma.kp, puma.cd, puma.cr, preload=PUSH)
    with pytest.raises(ks.DimensionError):
        ks.synthesize_preloaded(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, preload=PUSH[:3])
    with pytest.raises(ks.NonFiniteError):
        ks.synthesize_preloaded(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, preload=[np.inf, 0, 0, 0, 0, 0])
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize_preloaded(puma.arm, puma.q, -puma.kp, puma.cd, puma.cr, preload=PUSH)


# ---------------------------------------------------------------- the study, MuJoCo, the command line


def test_preload_study_degrades_linearly_for_the_unloaded_synthesis_only():
    s = preload.preload_study(magnitudes=[0.0, 25.0, 50.0])
    assert s["aware_angle_deg"].max() <= 0.15 and s["aware_ratio_error"].max() <= 3e-3
    assert s["settle_error"].max() <= 1e-9
    u = s["unloaded_angle_deg"]
    # At zero preload both are the paper's synthesis; the unloaded error grows with the preload.
    assert abs(u[0] - s["aware_angle_deg"][0]) < 1e-9 and u[1] < u[2]


def test_mujoco_confirms_the_load_aware_synthesis_at_50_newtons():
    """In MuJoCo the load-aware control at 50 N is as isotropic as the paper's synthesis with no preload at all
    (the time-domain model itself reads about 0.5° there, as in test_sim), the unloaded one is not."""
    pytest.importorskip("mujoco")
    r = preload.mujoco_check(50.0)
    paper = preload.mujoco_check(0.0)["unloaded"]
    aware, unloaded = r["aware"], r["unloaded"]
    assert aware["settle_error"] < 1e-4
    assert abs(aware["angle_deg"] - paper["angle_deg"]) < 0.05
    assert abs(aware["ratio_error"] - paper["ratio_error"]) < 1e-3
    assert unloaded["angle_deg"] > 10.0 and unloaded["ratio_error"] > 0.5


def test_cli_json_and_plot(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    png = tmp_path / "preload.png"
    assert ks.cli.main(["simulate", "--preload", "50", "--max", "50", "--steps", "2", "--no-mujoco",
                        "--json", "--plot", str(png)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["study"]["magnitude"] == [0.0, 50.0]
    assert doc["study"]["aware_angle_deg"][1] <= 0.15
    assert png.stat().st_size > 1000


def test_loaded_results_are_native_frozen_and_read_only(puma):
    s = ks.loaded(puma.arm, puma.q, puma.kp, PUSH)
    assert type(s) is ks.LoadedStiffness and type(s).__module__ == "kinestat._native"
    for name in ("C", "K", "G", "tangent", "J", "point", "wrench"):
        a = getattr(s, name)
        assert a.dtype == np.float64 and not a.flags.writeable, name
        assert a is getattr(s, name)  # made once, shared by every access
        with pytest.raises(ValueError):
            a[...] = 0.0
    with pytest.raises(AttributeError):
        s.C = np.eye(6)
    np.testing.assert_allclose(s.C @ s.K, np.eye(6), atol=1e-8)
    np.testing.assert_allclose(s.wrench, PUSH)
    # Without a Cartesian stiffness: K is None and the split raises the specific error.
    arm1 = ks.SerialChain.from_dh([0.0], [1.0], [0.0])
    t = ks.loaded(arm1, [0.0], [100.0], [10.0, 0, 0, 0, 0, 0])
    assert t.K is None and repr(t) == "LoadedStiffness(dof=1, |w|=10, relative_skew=n/a, has_K=False)"
    for name in ("K_sym", "K_skew", "relative_skew"):
        with pytest.raises(ks.SingularMatrixError) as e:
            getattr(t, name)
        assert e.value.kind == "NoCartesianStiffness"


def test_preloaded_result_is_native_frozen_and_read_only(puma):
    r = ks.synthesize_preloaded(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, preload=PUSH)
    assert type(r) is ks.PreloadedSynthesisResult and type(r).__module__ == "kinestat._native"
    for name in ("q", "q_e", "preload", "point", "G", "kc", "total", "tangent", "Kc", "C", "C_target",
                 "tangent_sym_eigenvalues", "kc_unloaded", "total_unloaded"):
        a = getattr(r, name)
        assert a.dtype == np.float64 and not a.flags.writeable, name
    with pytest.raises(AttributeError):
        r.stable = False
    assert r.arrangement == "parallel" and type(r.unloaded) is ks.SynthesisResult
    np.testing.assert_allclose(r.kc_unloaded, r.unloaded.kc, rtol=0, atol=1e-12 * np.abs(r.kc).max())
    np.testing.assert_allclose(r.total_unloaded, r.unloaded.total, rtol=0, atol=1e-12 * np.abs(r.total).max())
    assert repr(r).startswith("PreloadedSynthesisResult(arrangement='parallel', |w0|=50, ")


@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
def test_loaded_results_pickle_as_the_call_that_made_them(puma, arrangement):
    import pickle

    s = ks.loaded(puma.arm, puma.q, np.asarray(puma.kp) * 3, PUSH, [0.0, 0.0, 0.05], wrench_point=np.zeros(3))
    t = pickle.loads(pickle.dumps(s))
    assert type(t) is ks.LoadedStiffness and repr(t) == repr(s)
    for name in ("C", "K", "G", "tangent", "J", "point", "wrench"):
        np.testing.assert_array_equal(getattr(t, name), getattr(s, name), err_msg=name)
    r = ks.synthesize_preloaded(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, preload=PUSH,
                                arrangement=arrangement, tool_point=[0.0, 0.0, 0.05])
    u = pickle.loads(pickle.dumps(r))
    assert type(u) is ks.PreloadedSynthesisResult and repr(u) == repr(r) and u.arrangement == arrangement
    for name in ("q_e", "kc", "total", "C", "C_target", "G"):
        np.testing.assert_array_equal(getattr(u, name), getattr(r, name), err_msg=name)
    np.testing.assert_array_equal(u.unloaded.kc, r.unloaded.kc)
