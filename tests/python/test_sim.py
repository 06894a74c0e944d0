"""kinestat.sim: Verotti et al. 2016 §11.2 — the synthesized PUMA compliance verified quasi-statically (Rust Newton solver)
and in the time domain (MuJoCo), as the paper verifies it with MBDyn (Fig. 9, 10)."""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import kinestat as ks
from kinestat import sim

# In CI the `test` extra installs MuJoCo and these tests must run; elsewhere they are skipped without it.
if os.environ.get("CI"):
    import mujoco
else:
    mujoco = pytest.importorskip("mujoco")

RNG = np.random.default_rng(19970801)


def angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    c = float(a @ b) / (np.linalg.norm(a) * np.linalg.norm(b))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def unit(axis: int, magnitude: float) -> np.ndarray:
    v = np.zeros(3)
    v[axis] = magnitude
    return v


def rodrigues(theta: np.ndarray) -> np.ndarray:
    a = float(np.linalg.norm(theta))
    if a == 0.0:
        return np.eye(3)
    k = theta / a
    kx = ks.skew(k)
    return np.eye(3) + math.sin(a) * kx + (1.0 - math.cos(a)) * kx @ kx


@pytest.fixture(scope="module")
def setup() -> sim.PumaSetup:
    return sim.puma_setup()


# ---------------------------------------------------------------- the control being verified


def test_control_is_eq89_and_the_hand_formula(setup, golden):
    """k_c from ks.synthesize equals K_c = diag(I/c_d, I/c_r) − K_p pulled back by J, and eq. 89."""
    J = setup.arm.jacobian(setup.q_e)
    Kp = np.linalg.inv(J @ np.diag(1.0 / setup.k_p) @ J.T)
    target = np.diag([1 / setup.c_d] * 3 + [1 / setup.c_r] * 3)
    by_hand = J.T @ (target - Kp) @ J
    assert np.allclose(setup.k_c, by_hand, rtol=1e-9, atol=1e-7)
    printed = np.asarray(golden["eq89_kc"]["matrix"])
    assert np.max(np.abs(setup.k_c - printed)) <= 0.5 * 10.0 ** (-golden["eq89_kc"]["decimals"]) + 1e-9


# ---------------------------------------------------------------- quasi-static (Rust solver)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_quasi_static_force_with_control_is_isotropic(setup, axis):
    f = unit(axis, 0.2)
    r = sim.quasi_static(setup.arm, setup.q_e, setup.k_total, force=f)
    ratio = np.linalg.norm(r["displacement"]) / 0.2
    assert abs(ratio / setup.c_d - 1.0) < 0.01
    assert angle_deg(r["displacement"], f) < 0.5
    assert np.linalg.norm(r["rotation"]) < 1e-5
    assert r["residual"] < 1e-10 and 1 <= r["iterations"] <= 6


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_quasi_static_moment_with_control_is_isotropic(setup, axis):
    m = unit(axis, 0.5)
    r = sim.quasi_static(setup.arm, setup.q_e, setup.k_total, moment=m)
    ratio = np.linalg.norm(r["rotation"]) / 0.5
    assert abs(ratio / setup.c_r - 1.0) < 0.01
    assert angle_deg(r["rotation"], m) < 0.5
    assert np.linalg.norm(r["displacement"]) < 1e-5


def test_quasi_static_without_control_is_not_isotropic(setup):
    force_angles = [
        angle_deg(sim.quasi_static(setup.arm, setup.q_e, setup.k_passive, force=unit(i, 0.2))["displacement"],
                  unit(i, 0.2))
        for i in range(3)
    ]
    moment_angles = [
        angle_deg(sim.quasi_static(setup.arm, setup.q_e, setup.k_passive, moment=unit(i, 0.5))["rotation"],
                  unit(i, 0.5))
        for i in range(3)
    ]
    # Measured: 37.85°, 2.90°, 45.17° (forces); 34.01°, 6.06°, 4.09° (moments).
    assert max(force_angles) > 30.0 and max(moment_angles) > 30.0


def test_quasi_static_converges_to_linear_prediction_at_first_order(setup):
    f0, m0 = np.array([0.2, -0.1, 0.15]), np.array([0.3, 0.2, -0.4])
    errors = []
    for s in (1.0, 0.5, 0.25):
        r = sim.quasi_static(setup.arm, setup.q_e, setup.k_total, force=s * f0, moment=s * m0)
        twist = np.concatenate([r["displacement"], r["rotation"]])
        errors.append(np.linalg.norm(twist - r["linear"]))
    # ‖t − C w‖ = O(|w|²): halving the load quarters the error.
    assert errors[0] / errors[1] == pytest.approx(4.0, abs=0.4)
    assert errors[1] / errors[2] == pytest.approx(4.0, abs=0.4)


def test_quasi_static_errors(setup):
    arm = setup.arm
    with pytest.raises(ks.DimensionError):
        sim.quasi_static(arm, setup.q_e, np.eye(5), force=[0.1, 0, 0])
    with pytest.raises(ks.NonFiniteError):
        sim.quasi_static(arm, setup.q_e, setup.k_total, force=[np.nan, 0, 0])
    with pytest.raises(ks.ConvergenceError) as e:
        sim.quasi_static(arm, setup.q_e, setup.k_total, force=[50.0, 0, 0], max_iterations=1)
    assert e.value.iterations == 1 and e.value.residual > e.value.tolerance
    planar = ks.SerialChain.from_dh([0.0, 0.0], [1.0, 1.0], [0.0, 0.0])
    with pytest.raises(ks.SingularMatrixError) as e2:
        sim.quasi_static(planar, [0.1, 0.2], np.zeros((2, 2)), moment=[0, 0, 1.0])
    assert e2.value.iteration == 1


# ---------------------------------------------------------------- the MuJoCo model


def test_rotation_vector_inverts_rodrigues():
    for _ in range(50):
        axis = RNG.normal(size=3)
        theta = axis / np.linalg.norm(axis) * RNG.uniform(0.0, math.pi - 1e-6)
        assert np.allclose(sim.rotation_vector(rodrigues(theta)), theta, atol=1e-10)
    assert np.allclose(sim.rotation_vector(np.eye(3)), 0.0)
    assert np.allclose(sim.rotation_vector(rodrigues(np.array([0.0, 0.0, 1e-9]))), [0, 0, 1e-9], atol=1e-18)


def model_of(arm, q_e, kp, tool=None):
    m = mujoco.MjModel.from_xml_string(sim.build_mjcf(arm, q_e, kp, tool_point=tool))
    return m, mujoco.MjData(m), mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tool")


@pytest.mark.parametrize(
    "arm",
    [
        sim.puma_setup().arm,
        # Modified DH with a prismatic joint and offsets: the model must not assume z axes or revolute joints.
        ks.SerialChain.from_dh([0.1, 0.2, 0.05, 0.0], [0.3, 0.0, 0.25, 0.1], [0.4, -1.2, 0.7, 0.3],
                               offset=[0.2, 0.0, -0.3, 0.1], joint_types=["R", "P", "R", "R"], modified=True),
    ],
)
def test_mjcf_reproduces_forward_kinematics_and_jacobian(arm):
    """MuJoCo's qpos = q − q_e: the tool site pose and its Jacobian equal the chain's at any q."""
    n = arm.dof
    q_e = RNG.uniform(-1.0, 1.0, n)
    tool = np.array([0.02, -0.01, 0.05])
    m, d, site = model_of(arm, q_e, np.full(n, 300.0), tool)
    for _ in range(5):
        dq = RNG.uniform(-0.5, 0.5, n)
        d.qpos[:] = dq
        mujoco.mj_forward(m, d)
        T = arm.fk(q_e + dq)
        assert np.allclose(d.site_xpos[site], T[:3, :3] @ tool + T[:3, 3], atol=1e-12)
        assert np.allclose(d.site_xmat[site].reshape(3, 3), T[:3, :3], atol=1e-12)
        jp, jr = np.zeros((3, n)), np.zeros((3, n))
        mujoco.mj_jacSite(m, d, jp, jr, site)
        assert np.allclose(np.vstack([jp, jr]), arm.jacobian(q_e + dq, tool), atol=1e-12)


def _resolvable(lo: float, hi: float):
    """Floats in [lo, hi] that are exactly 0 or at least 1e-5 in magnitude. MuJoCo's compiler treats a body or
    site whose offset from its parent frame is below its mjEPS (1e-6) as the *same* frame ("sameframe"), so
    sub-micrometre links and sub-microradian twists are snapped away by MuJoCo, not by kinestat (found by
    hypothesis: a = 9.3e-7 m put the MuJoCo site on its body origin)."""
    return st.floats(lo, hi).map(lambda x: 0.0 if abs(x) < 1e-5 else x)


dh_row = st.tuples(
    _resolvable(-0.5, 0.5), _resolvable(-0.5, 0.5), _resolvable(-3.1, 3.1), _resolvable(-3.1, 3.1), st.booleans()
)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    rows=st.lists(dh_row, min_size=1, max_size=7),
    modified=st.booleans(),
    seed=st.integers(0, 2**31 - 1),
)
def test_mjcf_matches_any_dh_chain(rows, modified, seed):
    """Property: for random standard/modified DH chains with revolute and prismatic joints, the MuJoCo tool
    site follows the chain's forward kinematics at q_e + qpos."""
    d, a, alpha, offset, prismatic = (list(c) for c in zip(*rows))
    kinds = ["P" if p else "R" for p in prismatic]
    arm = ks.SerialChain.from_dh(d, a, alpha, offset=offset, joint_types=kinds, modified=modified)
    rng = np.random.default_rng(seed)
    n = arm.dof
    q_e = rng.uniform(-2.0, 2.0, n)
    m, dd, site = model_of(arm, q_e, np.full(n, 100.0))
    dq = rng.uniform(-0.5, 0.5, n)
    dd.qpos[:] = dq
    mujoco.mj_forward(m, dd)
    T = arm.fk(q_e + dq)
    assert np.allclose(dd.site_xpos[site], T[:3, 3], atol=1e-11)
    assert np.allclose(dd.site_xmat[site].reshape(3, 3), T[:3, :3], atol=1e-11)


def test_apply_ft_at_the_tool_point_is_jt_w(setup):
    """mj_applyFT at the current tool point gives the generalized force J(q)ᵀ [f; m] of the Rust core."""
    m, d, site = model_of(setup.arm, setup.q_e, setup.k_p)
    d.qpos[:] = RNG.uniform(-0.1, 0.1, 6)
    mujoco.mj_forward(m, d)
    f, mo = RNG.normal(size=3), RNG.normal(size=3)
    tau = np.zeros(6)
    mujoco.mj_applyFT(m, d, f, mo, d.site_xpos[site], int(m.site_bodyid[site]), tau)
    J = setup.arm.jacobian(setup.q_e + d.qpos)
    assert np.allclose(tau, J.T @ np.concatenate([f, mo]), atol=1e-12)


def test_mjcf_springs_and_damping_follow_the_paper(setup):
    m, _, _ = model_of(setup.arm, setup.q_e, setup.k_p)
    assert np.allclose(m.jnt_stiffness, setup.k_p)
    assert np.allclose(m.dof_damping, 1e-3 * setup.k_p)
    assert np.allclose(m.qpos_spring, 0.0)  # springref at q_e
    assert np.allclose(m.opt.gravity, 0.0)


def test_mjcf_rejects_bad_inputs(setup):
    with pytest.raises(ks.DimensionError) as e:
        sim.build_mjcf(setup.arm, setup.q_e, setup.k_p[:5])
    assert e.value.what == "k_p" and e.value.expected == (6,)
    with pytest.raises(ks.NonFiniteError):
        sim.build_mjcf(setup.arm, setup.q_e, np.full(6, np.nan))
    with pytest.raises(ks.InvalidInputError):
        sim.build_mjcf(setup.arm, setup.q_e, -setup.k_p)
    with pytest.raises(ks.InvalidInputError):
        sim.build_mjcf(setup.arm, setup.q_e, setup.k_p, link_masses=[1.0, 1.0, 1.0, 1.0, 1.0, 0.0])
    with pytest.raises(ks.InvalidInputError):
        sim.build_mjcf(setup.arm, setup.q_e, setup.k_p, timestep=0.0)
    with pytest.raises(ks.NonFiniteError):
        sim.build_mjcf(setup.arm, [np.nan] * 6, setup.k_p)
    with pytest.raises(ks.DimensionError):
        sim.simulate(setup.arm, setup.q_e, setup.k_p, np.eye(5))
    with pytest.raises(ks.InvalidInputError):
        sim.simulate(setup.arm, setup.q_e, setup.k_p, setup.k_c, stride=0)


# ---------------------------------------------------------------- the paper's experiment


@pytest.fixture(scope="module")
def paper_runs(setup):
    seq = sim.paper_load_sequence()
    runs = [
        sim.simulate(setup.arm, setup.q_e, setup.k_p, setup.k_c, seq),
        sim.simulate(setup.arm, setup.q_e, setup.k_p, None, seq),
    ]
    return seq, runs, sim.summarize(setup, runs, seq)


def test_load_sequence_is_the_papers(paper_runs):
    seq, runs, _ = paper_runs
    assert [load.label for load in seq.loads] == ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]
    peak = np.max(np.abs(runs[0].wrench), axis=0)
    assert np.allclose(peak, [0.2, 0.2, 0.2, 0.5, 0.5, 0.5], atol=1e-9)
    # Ramped down to zero after each load: the arm returns to q_e.
    assert np.allclose(runs[0].wrench[-1], 0.0)
    assert np.linalg.norm(runs[0].displacement[-1]) < 2e-5


def test_mujoco_static_limit_agrees_with_quasi_static(paper_runs):
    _, _, rows = paper_runs
    for row in rows:
        for key in ("with_control", "without_control"):
            assert row[key]["mujoco_vs_quasi_static"] < 0.01, (row["load"], key, row[key])


def test_mujoco_with_control_shows_local_isotropy(setup, paper_runs):
    _, _, rows = paper_runs
    for row in rows:
        e = row["with_control"]["mujoco"]
        c = setup.c_d if row["load"].startswith("F") else setup.c_r
        assert abs(e["ratio"] / c - 1.0) < 0.01, row
        assert e["angle_deg"] < 0.5, row
        bound = 1e-5  # rad under a force, m under a moment
        assert e["cross_talk"] < bound, row
    worst = max(row["without_control"]["mujoco"]["angle_deg"] for row in rows)
    assert worst > 30.0


def test_cli_writes_plot_and_json(tmp_path, capsys):
    png = tmp_path / "fig9.png"
    fig10 = tmp_path / "fig10.png"
    assert sim.main(["--plot", str(png), "--fig10", str(fig10), "--json", "--timestep", "1e-3"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [row["load"] for row in doc["loads"]] == ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]
    for path in (png, fig10):
        data = path.read_bytes()
        assert len(data) > 10_000 and data[:8] == b"\x89PNG\r\n\x1a\n"
    # The text summary is printed without --json, through the `kinestat simulate` dispatcher.
    from kinestat import cli

    assert cli.main(["simulate", "--timestep", "1e-3"]) == 0
    text = capsys.readouterr().out
    assert "Fx" in text and "MJ vs QS" in text
