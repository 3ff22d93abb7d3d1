//! The faer and LAPACK backends agree (run with `--features lapack`).

use crate::Rng;
use motionstyle_decomp::{Backend, Pca, RbfModel, Sharing};
use ndarray::Array2;

#[test]
fn pca_backends_agree() {
    let x = Rng::new(31).correlated(400, 20);
    let a = Pca::params(20)
        .backend(Backend::Faer)
        .fit(x.view())
        .unwrap();
    let b = Pca::params(20)
        .backend(Backend::Lapack)
        .fit(x.view())
        .unwrap();
    for (u, v) in a
        .all_explained_variance()
        .iter()
        .zip(b.all_explained_variance())
    {
        assert!((u - v).abs() < 1e-11 * a.total_variance(), "{u} vs {v}");
    }
    let err = (&a.components() - &b.components())
        .iter()
        .fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(
        err < 1e-8,
        "components differ by {err:e} (signs are fixed by the same rule)"
    );
}

#[test]
fn rbf_backends_agree() {
    let mut rng = Rng::new(32);
    let y = Array2::from_shape_fn((90, 6), |(t, k)| {
        20.0 * (t as f64 / (7.0 + k as f64)).sin() + rng.uniform()
    });
    for sharing in [Sharing::PerDof, Sharing::Shared] {
        let a = RbfModel::params(8)
            .sharing(sharing)
            .backend(Backend::Faer)
            .fit(y.view())
            .unwrap();
        let b = RbfModel::params(8)
            .sharing(sharing)
            .backend(Backend::Lapack)
            .fit(y.view())
            .unwrap();
        for (u, v) in a.rmse_per_dof().iter().zip(b.rmse_per_dof()) {
            assert!((u - v).abs() < 1e-10 * u.max(1.0), "{u} vs {v}");
        }
        let diff = (&a.evaluate_frames() - &b.evaluate_frames())
            .iter()
            .fold(0.0f64, |m, e| m.max(e.abs()));
        assert!(diff < 1e-9, "{sharing:?}: evaluations differ by {diff:e}");
    }
}
