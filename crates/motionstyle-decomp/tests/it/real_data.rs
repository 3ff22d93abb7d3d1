//! Measurements on real walks (Bandai-Namco dataset-2), read with a tiny private BVH reader so this crate
//! stays independent of the mocap crate. They skip, saying why, when the data are absent.

use motionstyle_decomp::{Pca, RbfModel, SfPair, rmse_table};
use ndarray::{Array2, Axis, s};
use std::path::{Path, PathBuf};

/// (channel names as `joint.channel`, frames × channels).
fn read_bvh(path: &Path) -> (Vec<String>, Array2<f64>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let (mut names, mut joint) = (Vec::new(), String::new());
    for line in lines.by_ref() {
        let tok: Vec<&str> = line.split_whitespace().collect();
        match tok.first().copied() {
            Some("ROOT" | "JOINT") => joint = tok[1].to_string(),
            Some("CHANNELS") => names.extend(tok[2..].iter().map(|c| format!("{joint}.{c}"))),
            Some("MOTION") => break,
            _ => {}
        }
    }
    let frames: usize = lines
        .next()
        .unwrap()
        .split(':')
        .nth(1)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    lines.next();
    let values: Vec<f64> = lines
        .take(frames)
        .flat_map(|l| l.split_whitespace().map(|v| v.parse::<f64>().unwrap()))
        .collect();
    (
        names.clone(),
        Array2::from_shape_vec((frames, names.len()), values).unwrap(),
    )
}

/// Rotation channels of every joint below the hips (the root and the hips carry the walking heading,
/// which the pipeline removes), unwrapped in time so ±180° crossings are not jumps.
fn pose_channels(names: &[String], d: &Array2<f64>) -> Array2<f64> {
    let keep: Vec<usize> = names
        .iter()
        .enumerate()
        .filter(|(_, n)| {
            n.ends_with("rotation") && !n.starts_with("joint_Root.") && !n.starts_with("Hips.")
        })
        .map(|(i, _)| i)
        .collect();
    let mut out = d.select(Axis(1), &keep);
    for mut col in out.columns_mut() {
        for t in 1..col.len() {
            let step = col[t] - col[t - 1];
            col[t] -= 360.0 * (step / 360.0).round();
        }
    }
    out
}

/// The dataset-2 walks of `style` (all walks for `""`), or `None` (skipping, or failing under
/// `MOTIONSTYLE_REQUIRE_DATA=1`) when the data are absent.
fn walks(style: &str) -> Option<Vec<PathBuf>> {
    let dir = motionstyle_testdata::shared("data/bandai-namco/dataset-2", "")?;
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name().is_some_and(|n| {
                n.to_string_lossy()
                    .starts_with(&format!("dataset-2_walk_{style}"))
            })
        })
        .collect();
    files.sort();
    Some(files)
}

#[test]
fn pca_variance_of_dataset_2_walks() {
    let Some(files) = walks("") else {
        return;
    };
    let seqs: Vec<Array2<f64>> = files
        .iter()
        .map(|f| {
            let (n, d) = read_bvh(f);
            pose_channels(&n, &d)
        })
        .collect();
    let views: Vec<_> = seqs.iter().map(|s| s.view()).collect();
    let pca = Pca::params(10).fit_stacked(&views).unwrap();
    let ratio = pca.all_explained_variance_ratio();
    assert!(
        (ratio.iter().sum::<f64>() - 1.0).abs() < 1e-9 && ratio.windows(2).all(|w| w[1] <= w[0])
    );
    let six: f64 = ratio[..6].iter().sum();
    eprintln!(
        "dataset-2 walks: {} files, {} postures × {} channels; 6 PCs explain {:.3}; PCs for 90/95/99 %: {}/{}/{}",
        files.len(),
        pca.n_samples(),
        pca.n_features(),
        six,
        pca.components_for(0.90).unwrap(),
        pca.components_for(0.95).unwrap(),
        pca.components_for(0.99).unwrap()
    );
}

#[test]
fn rmse_table_of_dataset_2_walks_without_warping() {
    // Whole takes cropped to a common length stand in for warped cycles: a measurement of the monotone
    // table on real trajectories, not the paper's Fig. 3 (the pipeline supplies cycles and warping).
    let Some(normal) = walks("normal_") else {
        return;
    };
    let load = |files: &[PathBuf]| -> Vec<Array2<f64>> {
        files
            .iter()
            .take(4)
            .map(|f| {
                let (n, d) = read_bvh(f);
                pose_channels(&n, &d)
            })
            .collect()
    };
    let neutral = load(&normal);
    let styles = ["active", "elderly", "exhausted", "youthful"]
        .map(|s| (s, load(&walks(&format!("{s}_")).unwrap())));
    let len = neutral
        .iter()
        .chain(styles.iter().flat_map(|(_, v)| v))
        .map(|a| a.nrows())
        .min()
        .unwrap()
        .min(120);
    let crop = |a: &Array2<f64>| a.slice(s![..len, ..]).to_owned();
    let neutral: Vec<_> = neutral.iter().map(crop).collect();
    let styled: Vec<(&str, Vec<Array2<f64>>)> = styles
        .iter()
        .map(|(s, v)| (*s, v.iter().map(crop).collect()))
        .collect();
    let groups: Vec<(&str, Vec<SfPair<'_>>)> = styled
        .iter()
        .map(|(s, v)| {
            (
                *s,
                v.iter()
                    .zip(&neutral)
                    .map(|(a, n)| SfPair {
                        stylistic: a.view(),
                        neutral: n.view(),
                    })
                    .collect(),
            )
        })
        .collect();
    let table = rmse_table(&groups, &RbfModel::params(8)).unwrap();
    for (style, row) in &table.rmse_per_dof {
        assert!(row.windows(2).all(|w| w[1] <= w[0]), "{style}: {row:?}");
        eprintln!(
            "{style}: RMSE/DOF (degrees) M=1..8: {:?}",
            row.iter()
                .map(|r| (r * 100.0).round() / 100.0)
                .collect::<Vec<_>>()
        );
    }
}
