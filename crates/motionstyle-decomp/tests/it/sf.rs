//! The RMSE/DOF table over style groups.

use crate::Rng;
use motionstyle_decomp::{RbfModel, SfPair, rmse_table, style_features};
use ndarray::Array2;

fn pairs<'a>(styled: &'a [Array2<f64>], neutral: &'a [Array2<f64>]) -> Vec<SfPair<'a>> {
    styled
        .iter()
        .zip(neutral)
        .map(|(s, n)| SfPair {
            stylistic: s.view(),
            neutral: n.view(),
        })
        .collect()
}

#[test]
fn table_is_the_mean_of_per_pair_paths_and_never_rises() {
    let mut rng = Rng::new(21);
    let mut seq = |amp: f64| {
        Array2::from_shape_fn((32, 5), |(t, k)| {
            amp * (t as f64 / 5.0 + k as f64).sin() + rng.uniform()
        })
    };
    let neutral = [seq(1.0), seq(1.0)];
    let happy = [seq(2.0), seq(2.5)];
    let sad = [seq(0.5)];
    let params = RbfModel::params(8);
    let groups = [
        ("happy", pairs(&happy, &neutral)),
        ("sad", pairs(&sad, &neutral)),
    ];
    let table = rmse_table(&groups, &params).unwrap();
    assert_eq!(
        table.rmse_per_dof.keys().collect::<Vec<_>>(),
        ["happy", "sad"]
    );
    for row in table.rmse_per_dof.values() {
        assert_eq!(row.len(), 8);
        assert!(
            row.windows(2).all(|w| w[1] <= w[0]) && row[7] < row[0],
            "{row:?}"
        );
    }
    let paths: Vec<Vec<f64>> = happy
        .iter()
        .zip(&neutral)
        .map(|(s, n)| {
            RbfModel::params(8)
                .fit(style_features(s.view(), n.view()).unwrap().view())
                .unwrap()
                .rmse_per_dof()
        })
        .collect();
    for (m, got) in table.rmse_per_dof["happy"].iter().enumerate() {
        let mean = (paths[0][m] + paths[1][m]) / 2.0;
        assert!((got - mean).abs() < 1e-15 * mean.max(1.0));
    }
    let json = serde_json::to_value(&table).unwrap();
    assert_eq!(json["rmse_per_dof"]["sad"].as_array().unwrap().len(), 8);
    assert_eq!(json["pairs"]["happy"], 2);
}
