//! Verotti et al. 2016 §11: the PUMA Jacobian at q_e (eq. 86), computed at the origin of frame 6 (docs/math.md §4).
use nalgebra::Point3;
use screw_core::SerialChain;

fn puma() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha).unwrap()
}

#[rustfmt::skip]
const EQ86: [[f64; 6]; 6] = [
    [-0.0375, -0.5629, -0.4512, -0.1699, -0.0196, -0.1937],
    [ 0.6050,  0.0000,  0.0000, -0.0407, -0.0283,  0.0047],
    [ 0.0000,  0.6050,  0.1879,  0.0792,  0.0737, -0.0497],
    [ 0.0000,  0.0000,  0.0000,  0.4226,  0.4532, -0.2412],
    [ 0.0000, -1.0000, -1.0000, -0.0000, -0.8660, -0.3473],
    [ 1.0000,  0.0000,  0.0000,  0.9063, -0.2113,  0.9062],
];

#[test]
fn puma_jacobian_matches_eq86_to_four_decimals() {
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    let j = puma().jacobian(&q, &Point3::origin()).unwrap();
    for (r, row) in EQ86.iter().enumerate() {
        for (c, &want) in row.iter().enumerate() {
            // Printed to 4 decimals: the computed value must round to it (half a unit in the last place).
            assert!(
                (j[(r, c)] - want).abs() <= 0.5e-4 + 1e-12,
                "J[{r},{c}] = {} vs {want}",
                j[(r, c)]
            );
        }
    }
}
