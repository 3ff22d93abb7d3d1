//! The few rotation helpers the walker needs: 3 × 3 matrices about the coordinate axes and their `Z Y X`
//! decomposition. Angles in degrees; matrices act on column vectors, as in BVH.

pub(crate) type Mat3 = [[f64; 3]; 3];
pub(crate) type Vec3 = [f64; 3];

fn cs(deg: f64) -> (f64, f64) {
    let r = deg.to_radians();
    (r.cos(), r.sin())
}

pub(crate) fn rx(deg: f64) -> Mat3 {
    let (c, s) = cs(deg);
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

pub(crate) fn ry(deg: f64) -> Mat3 {
    let (c, s) = cs(deg);
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

pub(crate) fn rz(deg: f64) -> Mat3 {
    let (c, s) = cs(deg);
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

pub(crate) fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

pub(crate) fn transpose(a: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = a[j][i];
        }
    }
    m
}

pub(crate) fn apply(a: &Mat3, v: Vec3) -> Vec3 {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

pub(crate) fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `Rz(z) · Ry(y) · Rx(x)` from the channel values `[z, y, x]`.
pub(crate) fn from_zyx(a: [f64; 3]) -> Mat3 {
    mul(&rz(a[0]), &mul(&ry(a[1]), &rx(a[2])))
}

/// `[z, y, x]` with `Rz(z) · Ry(y) · Rx(x) = m`, on the branch and the 360° turn nearest to `prev`, so that a
/// trajectory decomposed frame by frame stays continuous. Without `prev`, the branch with |y| ≤ 90° and angles in
/// (−180°, 180°].
pub(crate) fn to_zyx(m: &Mat3, prev: Option<[f64; 3]>) -> [f64; 3] {
    let y = (-m[2][0]).clamp(-1.0, 1.0).asin().to_degrees();
    let (z, x) = if m[2][0].abs() < 1.0 - 1e-12 {
        (
            m[1][0].atan2(m[0][0]).to_degrees(),
            m[2][1].atan2(m[2][2]).to_degrees(),
        )
    } else {
        // Gimbal lock: only z ∓ x is defined; keep x where it was.
        let x = prev.map_or(0.0, |p| p[2]);
        let zx = (-m[0][1]).atan2(m[1][1]).to_degrees();
        let z = if m[2][0] < 0.0 { zx + x } else { zx - x };
        (z, x)
    };
    let primary = [z, y, x];
    let Some(p) = prev else {
        return primary;
    };
    let alternate = [z + 180.0, 180.0 - y, x + 180.0];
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
        // A positive rotation about z takes x to y (right-handed).
        let v = apply(&rz(90.0), [1.0, 0.0, 0.0]);
        assert!((v[1] - 1.0).abs() < 1e-12 && v[0].abs() < 1e-12);
        let v = apply(&rx(90.0), [0.0, 1.0, 0.0]);
        assert!((v[2] - 1.0).abs() < 1e-12);
        let v = apply(&ry(90.0), [0.0, 0.0, 1.0]);
        assert!((v[0] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn decomposition_inverts_composition() {
        for &a in &[
            [10.0, 20.0, 30.0],
            [-170.0, 80.0, 5.0],
            [179.0, -45.0, -120.0],
        ] {
            let m = from_zyx(a);
            let b = to_zyx(&m, None);
            assert!(close(&from_zyx(b), &m), "{a:?} -> {b:?}");
        }
    }

    #[test]
    fn continuity_picks_the_branch_next_to_the_previous_frame() {
        // Heading 180° about y is z = x = 180°, y = 0 on the primary branch; from a previous frame near (0, 180, 0)
        // the alternate branch is the continuous one.
        let m = ry(178.0);
        let b = to_zyx(&m, Some([0.0, 179.0, 0.0]));
        assert!(close(&from_zyx(b), &m));
        assert!(
            b[0].abs() < 1e-9 && (b[1] - 178.0).abs() < 1e-9 && b[2].abs() < 1e-9,
            "{b:?}"
        );
        let b = to_zyx(&m, Some([365.0, 179.0, 0.0]));
        assert!((b[0] - 360.0).abs() < 1e-9, "{b:?}");
    }

    #[test]
    fn gimbal_lock_keeps_the_previous_x() {
        let m = from_zyx([30.0, 90.0, 10.0]);
        let b = to_zyx(&m, Some([31.0, 89.0, 10.0]));
        assert!(close(&from_zyx(b), &m), "{b:?}");
        assert!(
            (b[2] - 10.0).abs() < 1e-6 && (b[0] - 30.0).abs() < 1e-6,
            "{b:?}"
        );
        assert!(close(&mul(&transpose(&m), &m), &rx(0.0)));
    }
}
