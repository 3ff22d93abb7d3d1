//! PCA against identities and an independent covariance-eigenvalue route.

use crate::Rng;
use motionstyle_decomp::{DecompError, Pca};
use ndarray::{Array1, Array2, Axis, ShapeBuilder, concatenate, s};

/// Eigen-decomposition of a symmetric matrix by cyclic Jacobi rotations: slow, obviously correct.
fn jacobi_eigen(mut a: Array2<f64>) -> (Vec<f64>, Array2<f64>) {
    let n = a.nrows();
    let mut v = Array2::<f64>::eye(n);
    for _ in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .filter(|(i, j)| i != j)
            .map(|(i, j)| a[(i, j)].powi(2))
            .sum();
        if off < 1e-30 * a.iter().map(|x| x * x).sum::<f64>() {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if a[(p, q)] == 0.0 {
                    continue;
                }
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * a[(p, q)]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let (c, s) = (1.0 / (t * t + 1.0).sqrt(), t / (t * t + 1.0).sqrt());
                for k in 0..n {
                    let (akp, akq) = (a[(k, p)], a[(k, q)]);
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[(p, k)], a[(q, k)]);
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[(k, p)], v[(k, q)]);
                    v[(k, p)] = c * vkp - s * vkq;
                    v[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| a[(j, j)].total_cmp(&a[(i, i)]));
    let values = order.iter().map(|&i| a[(i, i)]).collect();
    let vectors = Array2::from_shape_fn((n, n), |(r, c)| v[(r, order[c])]);
    (values, vectors)
}

fn covariance(x: &Array2<f64>) -> Array2<f64> {
    let mean = x.mean_axis(Axis(0)).unwrap();
    let c = x - &mean;
    c.t().dot(&c) / (x.nrows() - 1) as f64
}

#[test]
fn components_are_orthonormal_with_positive_largest_loading() {
    let x = Rng::new(1).correlated(300, 12);
    let pca = Pca::params(12).fit(x.view()).unwrap();
    let q = pca.components();
    let gram = q.t().dot(&q);
    let err = (&gram - &Array2::<f64>::eye(12))
        .iter()
        .fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(err < 64.0 * f64::EPSILON * 12.0, "QᵀQ − I up to {err:e}");
    for col in q.columns() {
        let big = col
            .iter()
            .copied()
            .fold(0.0f64, |m, v| if v.abs() > m.abs() { v } else { m });
        assert!(big > 0.0, "largest loading {big} must be positive");
    }
}

#[test]
fn full_rank_round_trip_returns_the_input() {
    let x = Rng::new(2).correlated(80, 9);
    let pca = Pca::params(9).fit(x.view()).unwrap();
    let z = pca.transform(x.view()).unwrap();
    let back = pca.inverse_transform(z.view()).unwrap();
    let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = (&back - &x).iter().fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(
        err < 1e3 * f64::EPSILON * scale,
        "round trip error {err:e} at scale {scale}"
    );
    // the coefficients are centred and uncorrelated, with the explained variances on the diagonal
    let cz = covariance(&z);
    for i in 0..9 {
        for j in 0..9 {
            let want = if i == j {
                pca.explained_variance()[i]
            } else {
                0.0
            };
            assert!(
                (cz[(i, j)] - want).abs() < 1e-9 * pca.total_variance(),
                "cov[{i}][{j}] = {}",
                cz[(i, j)]
            );
        }
    }
}

#[test]
fn variances_descend_and_sum_to_the_total_variance() {
    let x = Rng::new(3).correlated(200, 15);
    let pca = Pca::params(4).fit(x.view()).unwrap();
    let all = pca.all_explained_variance();
    assert_eq!(all.len(), 15);
    assert!(all.windows(2).all(|w| w[1] <= w[0]), "{all:?}");
    let trace: f64 = covariance(&x).diag().sum();
    assert!((all.iter().sum::<f64>() - trace).abs() < 1e-12 * trace);
    assert!((pca.total_variance() - trace).abs() < 1e-12 * trace);
    let ratio = pca.all_explained_variance_ratio();
    assert!((ratio.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    assert_eq!(&pca.explained_variance_ratio()[..], &ratio[..4]);
    let kept: f64 = pca.explained_variance_ratio().iter().sum();
    assert!(
        kept < 1.0,
        "the kept ratio is over all components, not normalised to 1: {kept}"
    );
    let cum = pca.cumulative_explained_variance_ratio();
    for f in [0.5, 0.9, 0.95, 0.99, 1.0] {
        let k = pca.components_for(f).unwrap();
        assert!(
            cum[k - 1] >= f - 1e-15 && (k == 1 || cum[k - 2] < f),
            "{f}: {k} in {cum:?}"
        );
    }
    assert_eq!(pca.components_for(1.0).unwrap(), 15);
}

#[test]
fn agrees_with_covariance_eigendecomposition() {
    let x = Rng::new(4).correlated(500, 10);
    let pca = Pca::params(10).fit(x.view()).unwrap();
    let (values, mut vectors) = jacobi_eigen(covariance(&x));
    for mut col in vectors.columns_mut() {
        let big = col
            .iter()
            .copied()
            .fold(0.0f64, |m, v| if v.abs() > m.abs() { v } else { m });
        if big < 0.0 {
            col.mapv_inplace(|v| -v);
        }
    }
    for (a, b) in pca.explained_variance().iter().zip(&values) {
        assert!((a - b).abs() < 1e-10 * values[0], "{a} vs {b}");
    }
    let err = (&pca.components() - &vectors)
        .iter()
        .fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(err < 1e-8, "components differ by {err:e}");
    let mean: Array1<f64> = x.mean_axis(Axis(0)).unwrap();
    assert!(
        (&pca.mean() - &mean)
            .iter()
            .all(|e| e.abs() < 1e-12 * 100.0)
    );
}

#[test]
fn layout_of_the_input_does_not_change_the_result() {
    let x = Rng::new(5).correlated(60, 7);
    let fortran = {
        let mut f = Array2::<f64>::zeros((60, 7).f());
        f.assign(&x);
        f
    };
    let a = Pca::params(3).fit(x.view()).unwrap();
    let b = Pca::params(3).fit(fortran.view()).unwrap();
    let t = x.t().to_owned();
    let c = Pca::params(3).fit(t.t()).unwrap();
    assert_eq!(a, b);
    assert_eq!(a, c);
    // transform of a strided, reversed view equals transform of its owned copy
    let view = x.slice(s![..;-3, ..]);
    assert_eq!(
        a.transform(view).unwrap(),
        a.transform(view.to_owned().view()).unwrap()
    );
    let mut out = Array2::<f64>::zeros((3, view.nrows())); // written through a transposed view
    a.transform_into(view, out.view_mut().reversed_axes())
        .unwrap();
    assert_eq!(out.t(), a.transform(view).unwrap());
}

#[test]
fn stacked_blocks_equal_their_concatenation() {
    let x = Rng::new(6).correlated(90, 5);
    let blocks = [
        x.slice(s![..30, ..]),
        x.slice(s![30..31, ..]),
        x.slice(s![31.., ..]),
    ];
    let joined = concatenate(Axis(0), &blocks).unwrap();
    assert_eq!(
        Pca::params(5).fit_stacked(&blocks).unwrap(),
        Pca::params(5).fit(joined.view()).unwrap()
    );
    let mut bad = x.clone();
    bad[(45, 2)] = f64::INFINITY;
    let blocks = [bad.slice(s![..30, ..]), bad.slice(s![30.., ..])];
    assert!(matches!(
        Pca::params(2).fit_stacked(&blocks),
        Err(DecompError::NonFinite {
            row: 45,
            col: 2,
            ..
        })
    ));
}

#[test]
fn fewer_samples_than_features_keeps_a_full_spectrum() {
    let x = Rng::new(7).correlated(5, 12);
    let pca = Pca::params(5).fit(x.view()).unwrap();
    let ratio = pca.all_explained_variance_ratio();
    assert_eq!(ratio.len(), 5);
    assert!(
        ratio[4] < 1e-12,
        "5 centred samples span 4 dimensions: {ratio:?}"
    );
    assert!(matches!(
        Pca::params(6).fit(x.view()),
        Err(DecompError::TooManyComponents { max: 5, .. })
    ));
}

#[test]
fn serde_round_trip_keeps_every_bit() {
    let x = Rng::new(8).correlated(40, 6);
    let pca = Pca::params(3).fit(x.view()).unwrap();
    let back: Pca = serde_json::from_str(&serde_json::to_string(&pca).unwrap()).unwrap();
    assert_eq!(back, pca);
    assert_eq!(
        back.transform(x.view()).unwrap(),
        pca.transform(x.view()).unwrap()
    );
}
