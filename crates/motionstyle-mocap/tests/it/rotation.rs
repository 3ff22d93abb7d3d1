//! Rotations against hand-computed cases, an independent Rodrigues reference, and identities.

use motionstyle_mocap::rotation::{
    EulerOrder, Mat3, Quat, euler_alternative, euler_to_matrix, mat_mul, mat_vec, matrix_to_euler,
    transpose,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn max_diff(a: &Mat3, b: &Mat3) -> f64 {
    let mut d: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            d = d.max((a[i][j] - b[i][j]).abs());
        }
    }
    d
}

/// Rodrigues' formula, written independently of the library: rotate `v` by `deg` about unit axis `k`.
fn rodrigues(k: [f64; 3], deg: f64, v: [f64; 3]) -> [f64; 3] {
    let (s, c) = deg.to_radians().sin_cos();
    let kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    let kxv = [
        k[1] * v[2] - k[2] * v[1],
        k[2] * v[0] - k[0] * v[2],
        k[0] * v[1] - k[1] * v[0],
    ];
    [0, 1, 2].map(|i| v[i] * c + kxv[i] * s + k[i] * kv * (1.0 - c))
}

/// `R_a R_b R_c v` applied as three successive rotations of the vector: the last factor acts first.
fn euler_reference(order: EulerOrder, angles: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    let unit = |a: usize| {
        let mut e = [0.0; 3];
        e[a] = 1.0;
        e
    };
    let ax = order.axes();
    let v = rodrigues(unit(ax[2]), angles[2], v);
    let v = rodrigues(unit(ax[1]), angles[1], v);
    rodrigues(unit(ax[0]), angles[0], v)
}

#[test]
fn quarter_turns_about_the_first_two_axes_match_hand_computation() {
    // R = R_first(90°) · R_second(90°), worked out on paper from x→y→z→x quarter-turn images.
    let cases: [(EulerOrder, Mat3); 6] = [
        (EulerOrder::Xyz, [[0., 0., 1.], [1., 0., 0.], [0., 1., 0.]]),
        (
            EulerOrder::Xzy,
            [[0., -1., 0.], [0., 0., -1.], [1., 0., 0.]],
        ),
        (
            EulerOrder::Yxz,
            [[0., 1., 0.], [0., 0., -1.], [-1., 0., 0.]],
        ),
        (EulerOrder::Yzx, [[0., 0., 1.], [1., 0., 0.], [0., 1., 0.]]),
        (EulerOrder::Zxy, [[0., 0., 1.], [1., 0., 0.], [0., 1., 0.]]),
        (
            EulerOrder::Zyx,
            [[0., -1., 0.], [0., 0., 1.], [-1., 0., 0.]],
        ),
    ];
    for (order, want) in cases {
        let got = euler_to_matrix(order, [90.0, 90.0, 0.0]);
        assert!(max_diff(&got, &want) < 1e-15, "{}: {got:?}", order.name());
        let q = Quat::from_euler(order, [90.0, 90.0, 0.0]).to_matrix();
        assert!(max_diff(&q, &want) < 1e-15, "{} quaternion", order.name());
    }
}

#[test]
fn bvh_zxy_channel_order_applies_y_first() {
    // Bandai joints list Zrotation Xrotation Yrotation: R = Rz · Rx · Ry, so Y acts on the vector first.
    // Ry(90) takes z to x, then Rx(90) leaves x, then Rz(90) takes x to y.
    let m = euler_to_matrix(EulerOrder::Zxy, [90.0, 90.0, 90.0]);
    let v = mat_vec(&m, [0.0, 0.0, 1.0]);
    assert!(
        (v[0]).abs() < 1e-15 && (v[1] - 1.0).abs() < 1e-15 && v[2].abs() < 1e-15,
        "{v:?}"
    );
    // A 30° yaw alone turns x towards −z.
    let v = mat_vec(
        &euler_to_matrix(EulerOrder::Zxy, [0.0, 0.0, 30.0]),
        [1.0, 0.0, 0.0],
    );
    let (s, c) = 30f64.to_radians().sin_cos();
    assert!((v[0] - c).abs() < 1e-15 && v[1].abs() < 1e-15 && (v[2] + s).abs() < 1e-15);
}

#[test]
fn generic_angles_match_the_rodrigues_reference_for_all_orders() {
    let angles = [
        [30.0, -45.0, 60.0],
        [170.0, 80.0, -120.0],
        [-5.0, 12.5, 179.0],
    ];
    for order in EulerOrder::ALL {
        for a in angles {
            let m = euler_to_matrix(order, a);
            let q = Quat::from_euler(order, a);
            for v in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.3, -0.7, 2.0]] {
                let want = euler_reference(order, a, v);
                let by_m = mat_vec(&m, v);
                let by_q = q.rotate(v);
                for i in 0..3 {
                    assert!((by_m[i] - want[i]).abs() < 1e-14, "{} {a:?}", order.name());
                    assert!((by_q[i] - want[i]).abs() < 1e-14, "{} {a:?}", order.name());
                }
            }
        }
    }
}

#[test]
fn principal_angles_come_back_exactly() {
    for order in EulerOrder::ALL {
        for a in [
            [10.0, 20.0, 30.0],
            [-170.0, -89.0, 175.0],
            [0.0, 0.0, 0.0],
            [179.0, 45.0, -1.0],
        ] {
            let e = matrix_to_euler(order, &euler_to_matrix(order, a));
            for i in 0..3 {
                assert!(
                    (e[i] - a[i]).abs() < 1e-9,
                    "{} {a:?} -> {e:?}",
                    order.name()
                );
            }
        }
    }
}

#[test]
fn alternative_triple_is_the_same_rotation_on_the_other_branch() {
    for order in EulerOrder::ALL {
        let a = [25.0, 40.0, -70.0];
        let alt = euler_alternative(order, a);
        assert_eq!(alt, [-155.0, 140.0, 110.0]);
        let d = max_diff(&euler_to_matrix(order, a), &euler_to_matrix(order, alt));
        assert!(d < 1e-14, "{}", order.name());
        // Twice gives the original back.
        let back = euler_alternative(order, alt);
        for i in 0..3 {
            assert!((back[i] - a[i]).abs() < 1e-12);
        }
    }
}

#[test]
fn rotation_vectors_are_stable_near_zero_and_near_a_half_turn() {
    // Tiny angle: the vector must survive with full relative precision.
    let r = [1e-12, -2e-12, 3e-13];
    let back = Quat::from_rotation_vector(r).to_rotation_vector();
    for i in 0..3 {
        assert!((back[i] - r[i]).abs() < 1e-24, "{back:?}");
    }
    assert_eq!(Quat::IDENTITY.to_rotation_vector(), [0.0, 0.0, 0.0]);
    // Just short of π about a skew axis.
    let n = (1.0f64 + 4.0 + 9.0).sqrt();
    let theta = std::f64::consts::PI - 1e-9;
    let r = [1.0 / n, 2.0 / n, -3.0 / n].map(|c| c * theta);
    let back = Quat::from_rotation_vector(r).to_rotation_vector();
    for i in 0..3 {
        assert!((back[i] - r[i]).abs() < 1e-12, "{back:?} vs {r:?}");
    }
    // Exactly a half turn about z, from a matrix: angle π, axis ±z.
    let q = Quat::from_matrix(&euler_to_matrix(EulerOrder::Xyz, [0.0, 0.0, 180.0]));
    let v = q.to_rotation_vector();
    assert!(v[0].abs() < 1e-15 && v[1].abs() < 1e-15);
    assert!((v[2].abs() - std::f64::consts::PI).abs() < 1e-15);
}

#[test]
fn slerp_moves_at_constant_angular_speed() {
    let p = Quat::from_euler(EulerOrder::Zxy, [10.0, 20.0, 30.0]);
    let q = Quat::from_euler(EulerOrder::Zxy, [-40.0, 60.0, 100.0]);
    let total = (p.conjugate() * q).angle();
    for t in [0.0, 0.25, 0.5, 0.9, 1.0] {
        let s = p.slerp(q, t);
        assert!(
            ((p.conjugate() * s).angle() - t * total).abs() < 1e-12,
            "t = {t}"
        );
        assert!(
            ((s.conjugate() * q).angle() - (1.0 - t) * total).abs() < 1e-12,
            "t = {t}"
        );
    }
    // The sign of the target does not change the path.
    let a = p.slerp(q, 0.3);
    let b = p.slerp(-q, 0.3);
    assert!((a.dot(b).abs() - 1.0).abs() < 1e-15);
    // Nearly equal inputs take the linear fallback and stay unit.
    let r = p.slerp(p * Quat::from_axis(0, 1e-9), 0.5);
    assert!((r.norm() - 1.0).abs() < 1e-15 && r.dot(p) > 1.0 - 1e-15);
}

fn tait_bryan() -> impl Strategy<Value = [f64; 3]> {
    [-179.9f64..180.0, -89.9f64..89.9, -179.9f64..180.0]
}

fn unit_quat() -> impl Strategy<Value = Quat> {
    [-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0]
        .prop_filter("not near zero", |v| {
            v.iter().map(|c| c * c).sum::<f64>() > 1e-3
        })
        .prop_map(|v| Quat::new(v[0], v[1], v[2], v[3]).normalized())
}

fn config() -> Config {
    Config {
        cases: 512,
        rng_seed: RngSeed::Fixed(0x5EED_0002),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn euler_matrix_euler_round_trip(a in tait_bryan(), o in 0usize..6) {
        let order = EulerOrder::ALL[o];
        let m = euler_to_matrix(order, a);
        let e = matrix_to_euler(order, &m);
        // Angles come back within a conditioning of 1/cos(β) of rounding; the matrix always does.
        for i in 0..3 {
            prop_assert!((e[i] - a[i]).abs() < 1e-8, "{:?} {:?} -> {:?}", order, a, e);
        }
        prop_assert!(max_diff(&euler_to_matrix(order, e), &m) < 1e-14);
        let alt = euler_alternative(order, a);
        prop_assert!(max_diff(&euler_to_matrix(order, alt), &m) < 1e-13);
    }

    #[test]
    fn quaternions_agree_with_matrices(a in tait_bryan(), o in 0usize..6, v in [-5.0f64..5.0, -5.0f64..5.0, -5.0f64..5.0]) {
        let order = EulerOrder::ALL[o];
        let q = Quat::from_euler(order, a);
        let m = euler_to_matrix(order, a);
        prop_assert!((q.norm() - 1.0).abs() < 1e-15);
        prop_assert!(max_diff(&q.to_matrix(), &m) < 1e-15);
        let (x, y) = (q.rotate(v), mat_vec(&m, v));
        for i in 0..3 {
            prop_assert!((x[i] - y[i]).abs() < 1e-13);
        }
        let back = Quat::from_matrix(&m);
        prop_assert!((back.dot(q).abs() - 1.0).abs() < 1e-14);
        let e = q.to_euler(order);
        prop_assert!(max_diff(&euler_to_matrix(order, e), &m) < 1e-14);
    }

    #[test]
    fn products_compose_like_matrices(p in unit_quat(), q in unit_quat()) {
        let pq = (p * q).to_matrix();
        prop_assert!(max_diff(&pq, &mat_mul(&p.to_matrix(), &q.to_matrix())) < 1e-14);
        let inv = p.conjugate().to_matrix();
        prop_assert!(max_diff(&inv, &transpose(&p.to_matrix())) < 1e-15);
        prop_assert!(((p * p.conjugate()).dot(Quat::IDENTITY) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn log_and_exp_are_inverse(q in unit_quat()) {
        let r = q.to_rotation_vector();
        let n = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        prop_assert!(n <= std::f64::consts::PI + 1e-15);
        prop_assert!((n - q.angle()).abs() < 1e-14);
        let back = Quat::from_rotation_vector(r);
        prop_assert!((back.dot(q).abs() - 1.0).abs() < 1e-14);
    }
}
