//! Robots ready to use: the worked example of Verotti et al. 2016 (§11, the PUMA-like 6R arm) and two 7-DoF
//! research arms, the Franka Emika Panda and the KUKA LBR iiwa 14 R820.
//!
//! Each [`RobotExample`] carries the chain (base to flange, metres and radians), a passive joint stiffness
//! `k_p` (N·m/rad), a nominal posture `q` away from singularity and a target local isotropic compliance
//! `c_d` (m/N), `c_r` (rad/(N·m)).
//!
//! Where the numbers come from:
//! * **PUMA** — Verotti et al. 2016, Table 2 (standard DH), §11 (`q_e`, `c_d`, `c_r`).
//! * **Panda** — Franka's published modified (Craig) DH parameters, flange `d = 0.107` m after joint 7.
//! * **iiwa 14** — standard DH with the link offsets of KUKA's data sheet (`d₁ = 0.36`, `d₃ = 0.42`,
//!   `d₅ = 0.40` m) and the flange at `0.126` m after joint 7 (the media flange adds more).
//! * **Joint stiffnesses of the 7-DoF arms** — illustrative values of a harmonic-drive arm with joint torque
//!   sensors: the torsional stiffness of a harmonic drive of the size used at each joint (size 25 at the
//!   shoulder and elbow, 14–17 at the wrist: roughly `1e4` to `3e4` N·m/rad in the makers' catalogues),
//!   lowered by the torque sensor in series. They are not identified on a real robot: a calibration from
//!   measured loads and deflections is what gives a particular arm's values.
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

use nalgebra::Isometry3;
use screw_core::{DhOptions, SerialChain};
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
    /// A short name (`"puma"`, `"panda"`, `"iiwa14"`).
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

/// The KUKA LBR iiwa 14 R820, base to flange: standard DH with `d = [0.36, 0, 0.42, 0, 0.40, 0, 0.126]` m,
/// `a = 0`, `α = [−π/2, π/2, π/2, −π/2, −π/2, π/2, 0]`; nominal posture `[0, 0.5, 0, −1.2, 0, 1.0, 0]` rad
/// (shoulder, elbow and wrist bent, so no two joint axes align); target as for [`panda`].
///
/// ```
/// let ex = isocomp::examples::iiwa14();
/// let tip = ex.arm.base_from_tip(&[0.0; 7]).unwrap();
/// assert!((tip.translation.vector.z - 1.306).abs() < 1e-12); // stretched upright
/// ```
pub fn iiwa14() -> RobotExample {
    let d = [0.36, 0.0, 0.42, 0.0, 0.40, 0.0, 0.126];
    let a = [0.0; 7];
    let alpha = [
        -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, 0.0,
    ];
    RobotExample {
        name: "iiwa14",
        arm: dh_chain(&d, &a, &alpha, false, 0.0),
        kp: vec![3.0e4, 3.0e4, 2.0e4, 2.0e4, 1.2e4, 1.0e4, 1.0e4],
        q: vec![0.0, 0.5, 0.0, -1.2, 0.0, 1.0, 0.0],
        cd: 1.0e-3,
        cr: 2.0e-2,
    }
}

/// Every example, by name.
///
/// ```
/// let names: Vec<_> = isocomp::examples::all().iter().map(|e| e.name).collect();
/// assert_eq!(names, ["puma", "panda", "iiwa14"]);
/// ```
pub fn all() -> Vec<RobotExample> {
    vec![puma_verotti2016(), panda(), iiwa14()]
}

/// The example called `name` (`"puma"`, `"panda"`, `"iiwa14"`), or `None`.
///
/// ```
/// assert!(isocomp::examples::by_name("panda").is_some());
/// assert!(isocomp::examples::by_name("ur5").is_none());
/// ```
pub fn by_name(name: &str) -> Option<RobotExample> {
    match name {
        "puma" => Some(puma_verotti2016()),
        "panda" => Some(panda()),
        "iiwa14" => Some(iiwa14()),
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
