"""Impedance control for real arms from Python: null space, task-space inertia and damping design, the
orientation laws compared, SPD interpolation, the energy tank, and the closed loop in MuJoCo on the Panda."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import kinestat as ks
import kinestat.cli
import kinestat.impedance_sim
from kinestat import impedance as imp
from kinestat.errors import DimensionError, InvalidInputError, SingularMatrixError

SETTINGS = settings(max_examples=30, deadline=None)
PANDA = ks.examples.panda()
floats = st.floats(-1.0, 1.0, allow_nan=False)


def spd(n, scale=1.0):
    return arrays(np.float64, (n, n), elements=floats).map(lambda a: (a @ a.T + 0.2 * np.eye(n)) * scale)


postures = arrays(np.float64, (7,), elements=st.floats(-0.4, 0.4)).map(lambda d: PANDA.q + d)


def compliance(k=800.0):
    return imp.SpatialCompliance(np.eye(3), [k, 0.9 * k, 0.8 * k], imp.SpatialCompliance.co_stiffnesses_for(np.array([40.0, 35.0, 30.0])))


def rot(axis, angle):
    a = np.asarray(axis, dtype=float)
    return imp.se3_exp(np.concatenate([np.zeros(3), a / np.linalg.norm(a) * angle]))[:3, :3]


@SETTINGS
@given(postures, spd(7), arrays(np.float64, (7,), elements=floats), arrays(np.float64, (7,), elements=floats))
def test_null_space_torque_exerts_no_tool_wrench(q, M, qdot, dq):
    base = imp.ImpedanceController(PANDA.arm, compliance())
    ctl = imp.ArmImpedanceController(base, null_space_stiffness=np.full(7, 50.0), null_space_damping=np.full(7, 5.0),
                                     rest=q + 0.3 * dq, regularisation=0.0)
    H_v = PANDA.arm.fk(q)
    for m in (None, M):
        info = ctl.tick(q, qdot, H_v, M=m)
        J, tns = info.jacobian, info.null_space_torque
        Minv = np.eye(7) if m is None else np.linalg.inv(m)
        Jst = np.linalg.inv(J @ Minv @ J.T) @ J @ Minv
        assert np.linalg.norm(Jst @ tns) <= 1e-8 * (1 + np.linalg.norm(Jst) * np.linalg.norm(tns))
        np.testing.assert_allclose(imp.null_space_projector(J, m) @ (-50.0 * (q - (q + 0.3 * dq)) - 5.0 * qdot), tns,
                                   atol=1e-9 * (1 + np.linalg.norm(tns)))


@SETTINGS
@given(postures, spd(7))
def test_task_space_inertia_is_the_inverse_and_regularised_bounded(q, M):
    J = PANDA.arm.jacobian(q)
    A = J @ np.linalg.solve(M, J.T)
    np.testing.assert_allclose(imp.task_space_inertia(J, M, 0.0) @ A, np.eye(6), atol=1e-7 * np.linalg.cond(A))
    L = imp.task_space_inertia(J, M, 1e-2)
    bound = 1.0 / (1e-2 * min(np.trace(A[:3, :3]), np.trace(A[3:, 3:])) / 3.0)
    assert np.linalg.eigvalsh(L).max() <= bound * (1 + 1e-9)


@SETTINGS
@given(spd(6, 100.0), spd(6), arrays(np.float64, (6,), elements=st.floats(0.2, 2.0)))
def test_double_diagonalisation_decouples(K, L, zeta):
    d = imp.damping_double_diagonalization(K, L, zeta)
    Phi, w = d.modes, d.natural_frequencies
    np.testing.assert_allclose(Phi.T @ L @ Phi, np.eye(6), atol=1e-8)
    np.testing.assert_allclose(Phi.T @ K @ Phi, np.diag(w**2), atol=1e-8 * np.abs(K).max())
    np.testing.assert_allclose(Phi.T @ d.matrix @ Phi, np.diag(2 * zeta * w), atol=1e-8 * (1 + w.max()))
    assert np.all(np.diff(w) >= 0)
    assert np.linalg.eigvalsh(imp.damping_constant_ratio(K, L, 0.7)).min() > 0


LAWS = [("geometric", np.array([6.0, 4.0, 2.0])), ("quaternion", np.diag([10.0, 8.0, 6.0])),
        ("rotation-vector", np.diag([10.0, 8.0, 6.0]))]


@SETTINGS
@given(arrays(np.float64, (3,), elements=floats).filter(lambda a: np.linalg.norm(a) > 0.1),
       st.floats(0.0, 3.0), arrays(np.float64, (3,), elements=floats).filter(lambda a: np.linalg.norm(a) > 0.1),
       st.floats(-3.0, 3.0))
def test_orientation_stiffness_is_the_torque_derivative(axis, angle, vaxis, vangle):
    R_v = rot(vaxis, vangle)
    R_r = rot(axis, angle) @ R_v
    for law, k in LAWS:
        S = imp.orientation_stiffness(law, R_r, R_v, k)

        def fd(h):
            out = np.zeros((3, 3))
            for j in range(3):
                e = np.eye(3)[j] * h
                out[:, j] = -(imp.orientation_torque(law, rot(e, h) @ R_r, R_v, k)
                              - imp.orientation_torque(law, rot(-e, h) @ R_r, R_v, k)) / (2 * h)
            return out

        f1, f2 = fd(1e-4), fd(2e-4)
        bound = np.abs(f2 - f1).max() + 1e-10 * (1 + np.abs(S).max()) / 1e-4
        np.testing.assert_allclose(f1, S, rtol=0, atol=bound, err_msg=law)


def test_orientation_laws_at_30_90_150_degrees():
    """The geometric spring follows the scene; the quaternion-vector law with a base-axes K does not."""
    o = ks.impedance_sim.orientation_comparison(angles_deg=(30.0, 90.0, 150.0))
    assert np.all(o["disc_geometric"] < 1e-12)
    assert np.all(o["disc_quaternion"] > 0.05)
    # About z (stiffness λ1 + λ2 = 10): sin θ, 2 sin(θ/2), θ.
    for deg in (30.0, 90.0, 150.0):
        th = math.radians(deg)
        R = rot([0, 0, 1], th)
        K = imp.matched_orientation_stiffness([6.0, 4.0, 2.0], np.eye(3))
        assert abs(np.linalg.norm(imp.orientation_torque("geometric", R, np.eye(3), [6.0, 4.0, 2.0])) - 10 * math.sin(th)) < 1e-12
        assert abs(np.linalg.norm(imp.orientation_torque("quaternion", R, np.eye(3), K)) - 20 * math.sin(th / 2)) < 1e-12
        assert abs(np.linalg.norm(imp.orientation_torque("rotation-vector", R, np.eye(3), K)) - 10 * th) < 1e-12


def test_quaternion_error_is_hemisphere_safe():
    q = np.array([math.cos(0.1), 0.0, 0.0, math.sin(0.1)])
    e1, e2 = imp.quaternion_error([1.0, 0, 0, 0], q), imp.quaternion_error([1.0, 0, 0, 0], -q)
    np.testing.assert_allclose(e1, e2)
    assert e1[0] >= 0
    with pytest.raises(InvalidInputError):
        imp.quaternion_error([0.0, 0, 0, 0], q)


@SETTINGS
@given(spd(3, 10.0), spd(3, 10.0), st.floats(0.0, 1.0), st.sampled_from(["log-euclidean", "affine-invariant"]))
def test_spd_interpolation(K0, K1, s, method):
    Ks = imp.spd_interpolate(K0, K1, s, method)
    assert np.linalg.eigvalsh(Ks).min() > 0
    expect = (1 - s) * np.linalg.slogdet(K0)[1] + s * np.linalg.slogdet(K1)[1]
    assert abs(np.linalg.slogdet(Ks)[1] - expect) < 1e-8 * (1 + abs(expect))
    np.testing.assert_allclose(imp.spd_interpolate(K0, K1, 0.0, method), K0, atol=1e-9 * np.abs(K0).max())


@SETTINGS
@given(st.floats(0.0, 2.0), st.lists(st.floats(-1.0, 1.0), max_size=40))
def test_energy_tank_never_goes_negative_and_total_never_increases(t0, deltas):
    tank = imp.EnergyTank(t0, 0.0, 2.0)
    stored = 0.5
    for dv in deltas:
        before = stored + tank.energy
        if stored + dv >= 0 and tank.request(dv):
            stored += dv
        assert tank.energy >= 0.0
        assert stored + tank.energy <= before + 1e-12


def test_refusals():
    base = imp.ImpedanceController(PANDA.arm, compliance())
    ctl = imp.ArmImpedanceController(base, task_damping="double")
    H = PANDA.arm.fk(PANDA.q)
    with pytest.raises(InvalidInputError) as e:
        ctl.torque(PANDA.q, np.zeros(7), H)
    assert e.value.kind == "InertiaRequired"
    with pytest.raises(InvalidInputError):
        ctl.torque(PANDA.q, np.zeros(7), H, M=-np.eye(7))
    with pytest.raises(DimensionError):
        ctl.torque(PANDA.q, np.zeros(7), H, M=np.eye(6))
    with pytest.raises(InvalidInputError):
        imp.ArmImpedanceController(base, task_damping="critical")
    with pytest.raises(InvalidInputError):
        imp.ArmImpedanceController(base, task_damping="double", damping_ratio=0.0)
    with pytest.raises(SingularMatrixError):
        J = PANDA.arm.jacobian(PANDA.q)
        J[5] = 0.0
        imp.task_space_inertia(J, np.eye(7), 0.0)
    with pytest.raises(InvalidInputError):
        imp.spd_interpolate(np.eye(3), np.eye(3), 1.5)
    with pytest.raises(InvalidInputError):
        imp.EnergyTank(-1.0)
    assert "ArmImpedanceController(dof=7" in repr(ctl)


# ---------------------------------------------------------------------------------------------------------------
# MuJoCo on the Panda (short runs)
# ---------------------------------------------------------------------------------------------------------------

mujoco = pytest.importorskip("mujoco")
isim = ks.impedance_sim


@pytest.fixture(scope="module")
def setup():
    return isim.panda_setup()


@pytest.fixture(scope="module")
def holds(setup):
    return isim.run_hold(setup, 0.0), isim.run_hold(setup, 50.0)


def test_elbow_stays_with_null_space_stiffness(holds, setup):
    without, with_ = holds
    print(f"elbow after a 10 N push: without {without.summary['elbow_drift_final'] * 1e3:.4f} mm, "
          f"with 50 N·m/rad {with_.summary['elbow_drift_final'] * 1e3:.4f} mm")
    assert with_.summary["elbow_drift_final"] <= 1e-3
    # The tool: 10 N / K_y under the push, back at H_v after it.
    assert abs(with_.summary["tool_error_under_push"] - 10.0 / setup.k_t) < 0.02 * 10.0 / setup.k_t
    assert with_.summary["tool_error_final"] < 1e-3
    # A slow circle: the self-motion it excites stays with the null-space spring, drifts without it.
    c0, c1 = isim.run_trajectory(setup, 0.0), isim.run_trajectory(setup, 50.0)
    print(f"elbow once the circle closes: without {c0.summary['elbow_drift_final'] * 1e3:.3f} mm, "
          f"with {c1.summary['elbow_drift_final'] * 1e3:.3f} mm")
    assert c1.summary["elbow_drift_final"] <= 1e-3
    assert c1.summary["elbow_drift_final"] < 0.5 * c0.summary["elbow_drift_final"]


def test_damping_ratios_within_ten_percent(setup):
    r = isim.damping_ratios(setup)
    print("measured ζ", r["measured"], "ω", r["measured_frequencies"], "designed ω", r["natural_frequencies"])
    assert np.all(np.abs(r["measured"] - 1.0) <= 0.10), r["measured"]


def test_stiffness_change_through_the_tank(setup):
    free = isim.run_stiffness_change(setup, use_tank=False)
    assert free.summary["scale_reached"] == pytest.approx(1.6)
    assert free.summary["t_reached"] == pytest.approx(0.9, abs=0.01)
    # A small tank pays the stiffening only as fast as the damper refills it: the schedule waits.
    small = isim.run_stiffness_change(setup, tank_energy=0.0, tank_max=0.005)
    assert small.tank is not None and small.tank.min() >= 0.0 and small.tank.max() <= 0.005 + 1e-12
    assert not (small.summary["t_reached"] <= free.summary["t_reached"] + 0.01)
    print("schedule completed at", free.summary["t_reached"], "s without tank,", small.summary["t_reached"], "s with")


def test_closed_loop_energy_never_increases(setup):
    """No push, H_v at rest, null-space damper only: kinetic plus stored energy is non-increasing."""
    ctl = setup.controller(0.0, null_space_damping=5.0)
    c = setup.compliance()
    H_v = setup.arm.fk(setup.q0)
    md = isim._Model(setup)
    J = setup.arm.jacobian(setup.q0)
    md.d.qpos[:] = np.linalg.lstsq(J, np.array([0.01, -0.01, 0.005, 0.05, 0.0, -0.03]), rcond=None)[0]
    md.mj.mj_forward(md.m, md.d)
    energies = []
    for _ in range(800):
        md.mj.mj_step1(md.m, md.d)
        q = setup.q0 + md.d.qpos
        M = md.inertia()
        md.d.qfrc_applied[:] = ctl.torque(q, md.d.qvel, H_v, M=M)
        H_r = md.tool_pose()
        energies.append(0.5 * md.d.qvel @ M @ md.d.qvel + c.stored_energy(H_r, H_v))
        md.mj.mj_step2(md.m, md.d)
    e = np.asarray(energies)
    assert e[0] > 1e-3
    # Semi-implicit integration adds O(dt) per step to the energy balance: allow 1e-3 of the initial energy.
    assert np.all(np.diff(e) <= 1e-3 * e[0]), np.diff(e).max()
    assert e[-1] < 0.05 * e[0]


def test_cli_impedance_robot_panda(tmp_path, capsys):
    png = tmp_path / "run.png"
    assert ks.cli.main(["impedance", "--robot", "panda", "--plot", str(png), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert png.exists() and png.stat().st_size > 10_000
    assert report["hold_with_null_space"]["elbow_drift_final"] <= 1e-3
    assert set(report["orientation"]) >= {"geometric", "quaternion", "rotation-vector"}


def test_tick_and_damping_design_are_native_read_only_and_indexable():
    base = imp.ImpedanceController(PANDA.arm, compliance())
    ctl = imp.ArmImpedanceController(base, null_space_stiffness=np.full(7, 50.0), null_space_damping=np.full(7, 5.0),
                                     rest=PANDA.q, damping_ratio=0.7, task_damping="double")
    q, qdot = PANDA.q + 0.05, np.full(7, 0.1)
    H_v = PANDA.arm.fk(PANDA.q)
    t = ctl.tick(q, qdot, H_v, M=np.eye(7))
    assert type(t) is imp.ImpedanceTick and type(t).__module__ == "kinestat._native"
    assert t.keys() == ["tau", "null_space_torque", "task_inertia", "task_damping", "jacobian", "tool_pose",
                        "tool_velocity", "task_damping_wrench"]
    for k in t.keys():
        a = getattr(t, k)
        assert a is t[k] and a.dtype == np.float64 and not a.flags.writeable, k
    assert t.tau.shape == (7,) and t.jacobian.shape == (6, 7) and t.tool_pose.shape == (4, 4)
    with pytest.raises(KeyError):
        t["torque"]
    with pytest.raises(AttributeError):
        t.tau = np.zeros(7)
    assert repr(t).startswith("ImpedanceTick(tau=(7,), null_space_torque=(7,), task_inertia=(6, 6)")
    # `torque` is the tick's tau, as the caller's own writeable array.
    tau = ctl.torque(q, qdot, H_v, M=np.eye(7))
    assert tau.flags.writeable
    np.testing.assert_array_equal(tau, t.tau)
    d = ctl.damping_design(q, H_v, np.eye(7))
    assert type(d) is imp.DampingDesign and d.keys() == ["matrix", "natural_frequencies", "modes"]
    for k in d.keys():
        assert getattr(d, k) is d[k] and not d[k].flags.writeable
    assert repr(d).startswith("DampingDesign(natural_frequencies=[")


def test_tick_and_damping_design_pickle_as_their_fields():
    import pickle

    base = imp.ImpedanceController(PANDA.arm, compliance())
    ctl = imp.ArmImpedanceController(base, null_space_stiffness=np.full(7, 50.0), null_space_damping=np.full(7, 5.0),
                                     rest=PANDA.q, damping_ratio=0.7, task_damping="double")
    q, qdot, H_v = PANDA.q + 0.05, np.full(7, 0.1), PANDA.arm.fk(PANDA.q)
    for r in (ctl.tick(q, qdot, H_v, M=np.eye(7)), ctl.damping_design(q, H_v, np.eye(7))):
        u = pickle.loads(pickle.dumps(r))
        assert type(u) is type(r) and u.keys() == r.keys() and repr(u) == repr(r)
        for k in r.keys():
            np.testing.assert_array_equal(u[k], r[k], err_msg=k)
            assert not u[k].flags.writeable, k
    with pytest.raises(InvalidInputError):
        imp.ImpedanceTick._from_state({"tau": np.zeros(7)})
    with pytest.raises(InvalidInputError):
        imp.DampingDesign._from_state({"matrix": [[1.0]], "natural_frequencies": np.ones(6), "modes": np.eye(6)})
