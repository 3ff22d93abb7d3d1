//! The walker's thin layer over [`motionstyle_mocap::rotation`]: axis rotations by name, small vector sums, and `Z Y X`
//! decomposition that stays continuous from frame to frame.

use motionstyle_mocap::rotation::{self, EulerOrder};

pub(crate) use motionstyle_mocap::rotation::{Mat3, mat_mul as mul, mat_vec as apply, transpose};

pub(crate) type Vec3 = [f64; 3];

pub(crate) fn rx(deg: f64) -> Mat3 {
    rotation::axis_matrix(0, deg)
}

pub(crate) fn ry(deg: f64) -> Mat3 {
    rotation::axis_matrix(1, deg)
}

pub(crate) fn rz(deg: f64) -> Mat3 {
    rotation::axis_matrix(2, deg)
}

pub(crate) fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `Rz(z) · Ry(y) · Rx(x)` from the channel values `[z, y, x]`.
pub(crate) fn from_zyx(a: [f64; 3]) -> Mat3 {
    rotation::euler_to_matrix(EulerOrder::Zyx, a)
}

/// `[z, y, x]` with `Rz(z) · Ry(y) · Rx(x) = m`, on the Euler branch and the 360° turn nearest to `prev`, so that
/// a trajectory decomposed frame by frame stays continuous (a walker heading towards −Z has its root yaw near
/// 180°, where the principal angles would jump). Without `prev`, the principal triple.
pub(crate) fn to_zyx(m: &Mat3, prev: Option<[f64; 3]>) -> [f64; 3] {
    let primary = rotation::matrix_to_euler(EulerOrder::Zyx, m);
    let Some(p) = prev else {
        return primary;
    };
    let alternate = rotation::euler_alternative(EulerOrder::Zyx, primary);
    let near = |c: [f64; 3]| -> [f64; 3] { [0, 1, 2].map(|i| nearest_turn(c[i], p[i])) };
    let (a, b) = (near(primary), near(alternate));
    let dist = |c: &[f64; 3]| -> f64 { (0..3).map(|i| (c[i] - p[i]).powi(2)).sum() };
    if dist(&b) < dist(&a) { b } else { a }
}

/// `angle + k·360°` nearest to `reference`.
pub(crate) fn nearest_turn(angle: f64, reference: f64) -> f64 {
    angle - 360.0 * ((angle - reference) / 360.0).round()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() < 1e-12))
    }

    #[test]
    fn axis_rotations_turn_the_right_way() {
        // A positive rotation about z takes x to y (right-handed); about x, y to z; about y, z to x.
        let v = apply(&rz(90.0), [1.0, 0.0, 0.0]);
        assert!((v[1] - 1.0).abs() < 1e-12 && v[0].abs() < 1e-12);
        assert!((apply(&rx(90.0), [0.0, 1.0, 0.0])[2] - 1.0).abs() < 1e-12);
        assert!((apply(&ry(90.0), [0.0, 0.0, 1.0])[0] - 1.0).abs() < 1e-12);
        assert!(close(
            &from_zyx([10.0, 20.0, 30.0]),
            &mul(&rz(10.0), &mul(&ry(20.0), &rx(30.0)))
        ));
    }

    #[test]
    fn continuity_picks_the_branch_next_to_the_previous_frame() {
        // A 178° turn about y is z = x = 180°, y = 2° on the principal branch; from a previous frame near
        // (0, 179, 0) the alternate branch is the continuous one.
        let m = ry(178.0);
        let b = to_zyx(&m, Some([0.0, 179.0, 0.0]));
        assert!(close(&from_zyx(b), &m));
        assert!(
            b[0].abs() < 1e-9 && (b[1] - 178.0).abs() < 1e-9 && b[2].abs() < 1e-9,
            "{b:?}"
        );
        let b = to_zyx(&m, Some([365.0, 179.0, 0.0]));
        assert!((b[0] - 360.0).abs() < 1e-9, "{b:?}");
        let m = from_zyx([-179.0, 10.0, 5.0]);
        let b = to_zyx(&m, Some([178.0, 10.0, 5.0]));
        assert!(
            (b[0] - 181.0).abs() < 1e-9 && close(&from_zyx(b), &m),
            "{b:?}"
        );
    }
}
