//! Robots ready to use: the worked example of Verotti et al. 2016 (§11, the PUMA-like 6R arm) and two 7-DoF
//! research arms, the Franka Emika Panda and the UFACTORY xArm7. Both 7-DoF chains give the Jacobian of the
//! URDFs of the `example-robot-data` package (`panda_description`, `xarm_description`) to 1e-12 (checked by
//! the Python test suite).
//!
//! Each [`RobotExample`] carries the chain (base to flange, metres and radians), a passive joint stiffness
//! `k_p` (N·m/rad), a nominal posture `q` away from singularity and a target local isotropic compliance
//! `c_d` (m/N), `c_r` (rad/(N·m)).
//!
//! Where the numbers come from:
//! * **PUMA** — Verotti et al. 2016, Table 2 (standard DH), §11 (`q_e`, `c_d`, `c_r`).
//! * **Panda** — Franka's published modified (Craig) DH parameters, flange `d = 0.107` m after joint 7 (the
//!   `panda_link8` of Franka's URDF).
//! * **xArm7** — the joint origins of UFACTORY's URDF (see [`xarm7`]).
//! * **Joint stiffnesses of the 7-DoF arms** — plausible, not identified. A joint is a harmonic drive in
//!   series with what follows it, so `1/k = 1/k_gear + 1/k_rest`. `k_gear` is the catalogue torsional
//!   stiffness (Harmonic Drive CSF/CSG series, the high-torque-region value `K₃`) of the gear size such a joint
//!   uses: of order `4e4` N·m/rad for size 25 (shoulder, elbow), `1.3e4` for size 17 and `0.6e4` for size 14
//!   (wrist). The Panda's joint torque sensors (strain-gauge flexures) and the output bearings halve that:
//!   `k_p = [2.0, 2.0, 1.8, 1.8, 1.0, 1.0, 1.0]·1e4` N·m/rad. The xArm7 has no torque sensors but smaller
//!   gears (sizes 20 and 14), and the catalogue's low-torque-region value `K₁`, about half of `K₃`, applies
//!   at the small loads of a compliance test: `k_p = [1.6, 1.6, 1.0, 1.0, 0.5, 0.5, 0.5]·1e4` N·m/rad. A
//!   calibration of a particular arm from measured loads and deflections is what gives its real values.
//!
//! ```
//! use isocomp::examples;
//! let panda = examples::panda();
//! assert_eq!(panda.arm.dof(), 7);
//! let tip = panda.arm.base_from_tip(&[0.0; 7]).unwrap();
//! // Zero posture: the flange is 0.088 m forward and 0.333 + 0.316 + 0.384 − 0.107 m up.
//! assert!((tip.translation.vector.x - 0.088).abs() < 1e-12);
//! assert!((tip.translation.vector.z - 0.926).abs() < 1e-12);
//! ```

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use screw_core::{DhOptions, Joint, JointKind, SerialChain};
use std::f64::consts::FRAC_PI_2;

/// A robot, its passive joint stiffness, a nominal posture and a target local isotropic compliance.
///
/// ```
/// let puma = isocomp::examples::puma_verotti2016();
/// assert_eq!((puma.arm.dof(), puma.kp.len(), puma.q.len()), (6, 6, 6));
/// assert_eq!((puma.cd, puma.cr), (2.0e-3, 1.7e-3));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RobotExample {
    /// A short name (`"puma"`, `"panda"`, `"xarm7"`).
    pub name: &'static str,
    /// Base to flange (the PUMA: to the origin of frame 6, the paper's tool point).
    pub arm: SerialChain,
    /// Passive joint stiffnesses `k_p`, N·m/rad.
    pub kp: Vec<f64>,
    /// The nominal posture, radians.
    pub q: Vec<f64>,
    /// Target translational compliance `c_d`, m/N.
    pub cd: f64,
    /// Target rotational compliance `c_r`, rad/(N·m).
    pub cr: f64,
}

/// The PUMA-like arm of Verotti et al. 2016, §11: Table 2 (standard DH and `k_p`), `q_e` of eq. 85,
/// `c_d = 2e-3` m/N, `c_r = 1.7e-3` rad/(N·m).
///
/// ```
/// let ex = isocomp::examples::puma_verotti2016();
/// assert!((ex.q[1].to_degrees() - 15.0).abs() < 1e-12);
/// ```
pub fn puma_verotti2016() -> RobotExample {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    RobotExample {
        name: "puma",
        arm: dh_chain(&d, &a, &alpha, false, 0.0),
        kp: vec![550.0, 470.0, 630.0, 770.0, 660.0, 530.0],
        q: [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0]
            .map(f64::to_radians)
            .to_vec(),
        cd: 2.0e-3,
        cr: 1.7e-3,
    }
}

/// The Franka Emika Panda, base (`panda_link0`) to flange (`panda_link8`): Franka's modified DH table, rows
/// `(α_{i−1}, a_{i−1}, d_i)`, flange `d = 0.107` m; the nominal posture is Franka's "ready" pose
/// `[0, −π/4, 0, −3π/4, 0, π/2, π/4]`; target `c_d = 1e-3` m/N, `c_r = 2e-2` rad/(N·m) (1000 N/m and
/// 50 N·m/rad, the range of the Cartesian impedance controllers Panda users run).
///
/// ```
/// let ex = isocomp::examples::panda();
/// assert_eq!((ex.arm.dof(), ex.name), (7, "panda"));
/// ```
pub fn panda() -> RobotExample {
    let d = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0];
    let a = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088];
    let alpha = [
        0.0, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2,
    ];
    let quarter = std::f64::consts::FRAC_PI_4;
    RobotExample {
        name: "panda",
        arm: dh_chain(&d, &a, &alpha, true, 0.107),
        kp: vec![2.0e4, 2.0e4, 1.8e4, 1.8e4, 1.0e4, 1.0e4, 1.0e4],
        q: vec![0.0, -quarter, 0.0, -3.0 * quarter, 0.0, FRAC_PI_2, quarter],
        cd: 1.0e-3,
        cr: 2.0e-2,
    }
}

/// The UFACTORY xArm7, base (`link_base`) to flange (`link_eef`, the frame of joint 7): the joint origins of
/// UFACTORY's URDF (`xarm_description/urdf/xarm7.urdf`, as shipped by the `example-robot-data` package),
/// row `(x, y, z, roll)` of each joint frame in the previous one, every axis `z`. Those are the modified DH
/// parameters UFACTORY publishes (`d₁ = 0.267`, `d₃ = 0.293`, `a₃ = 0.0525`, `a₄ = 0.0775`, `d₅ = 0.3425`,
/// `a₆ = 0.076`, `d₇ = 0.097` m), written as the URDF writes them: the twists are `±1.5708` rad there, not
/// `±π/2`, and kept so, so that the Jacobian is that of the URDF to rounding. Nominal posture
/// `[0, −0.5, 0, 0.9, 0, 1.4, 0]` rad (shoulder, elbow and wrist bent: `cond(J) ≈ 8.9`); target as for
/// [`panda`].
///
/// ```
/// let ex = isocomp::examples::xarm7();
/// let tip = ex.arm.base_from_tip(&[0.0; 7]).unwrap();
/// // Zero posture: up 0.267 + 0.293, the forearm and flange back down, 0.0525 + 0.0775 + 0.076 forward.
/// assert!((tip.translation.vector.z - (0.267 + 0.293 - 0.3425 - 0.097)).abs() < 1e-4);
/// assert!((tip.translation.vector.x - 0.206).abs() < 1e-4);
/// ```
pub fn xarm7() -> RobotExample {
    // The URDF's quarter turn, written to four decimals there: kept so that J is the URDF's to rounding.
    #[allow(clippy::approx_constant)]
    const Q: f64 = 1.5708;
    // (x, y, z, roll) of each joint origin, from the URDF.
    const ORIGINS: [[f64; 4]; 7] = [
        [0.0, 0.0, 0.267, 0.0],
        [0.0, 0.0, 0.0, -Q],
        [0.0, -0.293, 0.0, Q],
        [0.0525, 0.0, 0.0, Q],
        [0.0775, -0.3425, 0.0, Q],
        [0.0, 0.0, 0.0, Q],
        [0.076, 0.097, 0.0, -Q],
    ];
    let joints = ORIGINS
        .iter()
        .enumerate()
        .map(|(i, &[x, y, z, roll])| {
            Joint::new(
                format!("joint{}", i + 1),
                JointKind::Revolute,
                Isometry3::from_parts(
                    Translation3::new(x, y, z),
                    UnitQuaternion::from_euler_angles(roll, 0.0, 0.0),
                ),
                Vector3::z_axis(),
            )
        })
        .collect();
    let arm = match SerialChain::new(joints, Isometry3::identity()) {
        Ok(arm) => arm,
        Err(e) => unreachable!("constant joint table rejected: {e}"),
    };
    RobotExample {
        name: "xarm7",
        arm,
        kp: vec![1.6e4, 1.6e4, 1.0e4, 1.0e4, 0.5e4, 0.5e4, 0.5e4],
        q: vec![0.0, -0.5, 0.0, 0.9, 0.0, 1.4, 0.0],
        cd: 1.0e-3,
        cr: 2.0e-2,
    }
}

/// Every example, by name.
///
/// ```
/// let names: Vec<_> = isocomp::examples::all().iter().map(|e| e.name).collect();
/// assert_eq!(names, ["puma", "panda", "xarm7"]);
/// ```
pub fn all() -> Vec<RobotExample> {
    vec![puma_verotti2016(), panda(), xarm7()]
}

/// The example called `name` (`"puma"`, `"panda"`, `"xarm7"`), or `None`.
///
/// ```
/// assert!(isocomp::examples::by_name("panda").is_some());
/// assert!(isocomp::examples::by_name("ur5").is_none());
/// ```
pub fn by_name(name: &str) -> Option<RobotExample> {
    match name {
        "puma" => Some(puma_verotti2016()),
        "panda" => Some(panda()),
        "xarm7" => Some(xarm7()),
        _ => None,
    }
}

/// A constant DH table: the tables above are finite and of equal lengths, so the constructor cannot fail.
fn dh_chain(d: &[f64], a: &[f64], alpha: &[f64], modified: bool, flange: f64) -> SerialChain {
    let opts = DhOptions {
        modified,
        ..Default::default()
    };
    match SerialChain::from_dh_with(d, a, alpha, &opts) {
        Ok(chain) if flange == 0.0 => chain,
        Ok(chain) => chain.with_tool(Isometry3::translation(0.0, 0.0, flange)),
        Err(e) => unreachable!("constant DH table rejected: {e}"),
    }
}
