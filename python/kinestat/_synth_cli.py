"""``kinestat synth``: control-stiffness synthesis for isotropic compliance from the command line.

Default: the PUMA example of Verotti et al. 2016 §11 (local isotropy, parallel arrangement); ``--robot panda``
or ``--robot xarm7`` for the 7-DoF examples, ``--urdf FILE --base L --tip L`` for any arm. Angles in degrees.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any, List, Optional, Sequence

import numpy as np

from .errors import KinestatError
from .synthesis import ARRANGEMENTS, KINDS, SynthesisResult, synthesize


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="kinestat synth",
        description=(
            "Synthesise the control stiffness that gives a serial arm an isotropic compliance at its tool point "
            "(Verotti et al. 2016). Without --urdf: the PUMA example of the paper (section 11)."
        ),
    )
    src = p.add_argument_group("arm (default: the PUMA of Verotti et al. 2016 Table 2)")
    src.add_argument("--robot", default="puma", choices=("puma", "panda", "xarm7"),
                     help="an example arm with its k_p, nominal posture, c_d and c_r (default puma)")
    src.add_argument("--urdf", metavar="FILE", help="URDF file of the arm")
    src.add_argument("--base", metavar="LINK", help="base link of the chain (with --urdf)")
    src.add_argument("--tip", metavar="LINK", help="tip link of the chain (with --urdf)")
    p.add_argument("--q", nargs="+", type=float, metavar="DEG", help="posture, degrees (revolute) / metres")
    p.add_argument("--kp", nargs="+", type=float, metavar="K", help="passive joint stiffnesses, N m/rad")
    p.add_argument("--kind", default="local", choices=KINDS, help="kind of isotropic compliance (default local)")
    p.add_argument("--arrangement", default="parallel", choices=ARRANGEMENTS, help="default parallel")
    p.add_argument("--cd", type=float, help="translational compliance c_d, m/N (default 2.0e-3)")
    p.add_argument("--cr", type=float, help="rotational compliance c_r, rad/(N m) (default 1.7e-3)")
    p.add_argument(
        "--wrench", nargs=6, type=float, metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"),
        help="task wrench [f; m] at the tool point, base axes (screw kinds)",
    )
    p.add_argument("--wrench-point", nargs=3, type=float, metavar=("X", "Y", "Z"),
                   help="base-frame point the wrench moment is taken about (default: the tool point)")
    p.add_argument("--twist-axis-offset", nargs=3, type=float, metavar=("RX", "RY", "RZ"),
                   help="twist axis offset r from the tool point, metres, perpendicular to f (kind screw)")
    p.add_argument("--tool-point", nargs=3, type=float, metavar=("X", "Y", "Z"),
                   help="tool point in tip-frame coordinates (default: the tip origin)")
    p.add_argument("--nullspace-stiffness", type=float, metavar="K",
                   help="redundant arms: the self-motion stiffness N^T k N to set, N m/rad (default: the "
                        "synthesis' own)")
    p.add_argument("--max-cond", type=float, default=1e4, help="refuse postures with cond(J) above (1e4)")
    p.add_argument("--json", action="store_true", help="machine-readable output (keys J, Cp, Kp, Kc, kc, C, report)")
    p.add_argument("--plot", metavar="PNG", help="draw the compliance ellipsoids before/after control (matplotlib)")
    p.add_argument("--precision", type=int, default=2, help="decimals of the tables (default 2)")
    return p


def _finite_or_str(x: Any) -> Any:
    """JSON has no inf/NaN: write them as strings rather than emitting invalid JSON."""
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    if isinstance(x, dict):
        return {k: _finite_or_str(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_finite_or_str(v) for v in x]
    return x


def _table(name: str, m: np.ndarray, precision: int) -> str:
    m = np.atleast_2d(m)
    # Adding 0.0 after rounding turns -0.0 into 0.0, so tables do not show "-0.00".
    cells = [[f"{round(float(v), precision) + 0.0:.{precision}f}" for v in row] for row in m]
    width = max(len(c) for row in cells for c in row)
    lines = [f"{name}  ({m.shape[0]}x{m.shape[1]})"]
    lines += ["  " + "  ".join(c.rjust(width) for c in row) for row in cells]
    return "\n".join(lines)


def _fmt(x: Optional[float], spec: str = ".3g") -> str:
    return "-" if x is None else format(x, spec)


def _human(res: SynthesisResult, q_deg: Sequence[float], source: str, precision: int) -> str:
    r = res.report
    out: List[str] = [
        f"kinestat synth — {source}",
        f"kind {r['kind']}, arrangement {r['arrangement']}, dof {r['dof']}",
        "q [deg] = " + ", ".join(f"{v:g}" for v in q_deg),
        "tool point P [m] = " + ", ".join(f"{v:.4f}" for v in res.point),
        "",
        _table("J  Jacobian at P, linear-first, base axes", res.J, 4),
        "",
        _table("Kp  passive Cartesian stiffness", res.Kp, precision),
        "",
        _table("Kc  Cartesian control stiffness", res.Kc, precision),
        "",
        _table("kc  joint control stiffness", res.kc, precision),
        "",
        _table("C  resulting compliance (x 1e3)", res.C * 1e3, max(precision, 4)),
        "",
        "checks (unit wrenches at P on the realised compliance):",
        f"  {'wrench':<8}{'holds':<7}{'angle [deg]':>14}{'distance [m]':>15}",
    ]
    for c in r["checks"]:
        out.append(
            f"  {c['label']:<8}{('yes' if c['holds'] else 'NO'):<7}"
            f"{_fmt(c['angle_deg'], '.3e'):>14}{_fmt(c['distance'], '.3e'):>15}"
        )
    eig = ", ".join(f"{v:.2f}" for v in r["joint_sym_eigenvalues"])
    out += [
        "",
        f"cond(J) = {r['jacobian_cond']:.4g}    residual |C - C_target|/|C_target| = {r['target_residual']:.3g}",
        f"eigenvalues of sym(total joint stiffness) = [{eig}]",
        f"stable: {'yes' if r['stable'] else 'NO'}    all checks hold: {'yes' if r['all_checks_hold'] else 'NO'}"
        f"    non-conservative control: {'yes' if r['non_conservative'] else 'no'}",
    ]
    sm = r.get("self_motion_stiffness")
    if sm is not None:
        vals = ", ".join(f"{v:.6g}" for v in np.atleast_1d(np.linalg.eigvalsh(0.5 * (sm + sm.T))))
        out.append(f"self-motion stiffness N^T k N (eigenvalues) = [{vals}] N m/rad")
    if r["non_conservative"]:
        skew = r["kc_cartesian"]["relative_skew"]
        out.append(f"  (K_c has a skew-symmetric part, |skew|/|K_c| = {skew:.3g}: the control needs power)")
    return "\n".join(out)


def run_synth(argv: List[str]) -> int:
    """Run ``kinestat synth`` with ``argv``; returns the exit status (0 ok, 1 kinestat error, 2 usage)."""
    from . import examples
    from ._native import SerialChain

    parser = _parser()
    a = parser.parse_args(argv)
    ex = examples.by_name(a.robot)
    try:
        if a.urdf:
            if not (a.base and a.tip):
                parser.error("--urdf needs --base and --tip")
            arm = SerialChain.from_urdf(a.urdf, a.base, a.tip)
            if a.q is None or a.kp is None:
                parser.error("--urdf needs --q (degrees) and --kp")
            source = f"{a.urdf} ({a.base} -> {a.tip})"
        else:
            arm = ex.arm
            source = {
                "puma": "PUMA example, Verotti et al. 2016 section 11",
                "panda": "Franka Emika Panda example (Franka's modified DH, flange at 0.107 m)",
                "xarm7": "UFACTORY xArm7 example (joint origins of UFACTORY's URDF)",
            }[a.robot]
        q_in = np.asarray(a.q if a.q is not None else ex.q_deg, dtype=np.float64)
        kp = np.asarray(a.kp if a.kp is not None else ex.kp, dtype=np.float64)
        if q_in.shape != (arm.dof,):
            parser.error(f"--q: expected {arm.dof} values, got {q_in.size}")
        # Degrees for revolute joints, metres for prismatic ones.
        revolute = np.array([t == "revolute" for t in arm.joint_types])
        q = np.where(revolute, np.radians(q_in), q_in)
        res = synthesize(
            arm,
            q,
            kp,
            a.cd if a.cd is not None else ex.cd,
            a.cr if a.cr is not None else ex.cr,
            kind=a.kind,
            arrangement=a.arrangement,
            wrench=a.wrench,
            twist_axis_offset=a.twist_axis_offset,
            wrench_point=a.wrench_point,
            tool_point=a.tool_point,
            max_cond=a.max_cond,
            nullspace_stiffness=a.nullspace_stiffness,
        )
    except KinestatError as e:
        print(f"kinestat synth: error: {e}", file=sys.stderr)
        return 1
    if a.plot:
        try:
            import matplotlib

            matplotlib.use("Agg")
            from .plot import save_compliance_ellipsoids
        except ImportError:
            print("kinestat synth: --plot needs matplotlib: pip install 'kinestat[plot]'", file=sys.stderr)
            return 1
        save_compliance_ellipsoids(
            a.plot, res.Cp, res.C, title=f"{res.report['kind']} isotropic compliance, {res.report['arrangement']}"
        )
    if a.json:
        doc = res.to_dict()
        doc["q_deg"] = q_in.tolist()
        doc["source"] = source
        if a.plot:
            doc["plot"] = a.plot
        print(json.dumps(_finite_or_str(doc), allow_nan=False))
    else:
        print(_human(res, q_in.tolist(), source, a.precision))
        if a.plot:
            print(f"\ncompliance ellipsoids written to {a.plot}")
    return 0
