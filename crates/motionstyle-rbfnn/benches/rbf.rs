//! Training and prediction at the sizes of the paper's use: Q = 15-400 sequences, m = 60-200 frames; one
//! 60-DOF, 120-frame translation and one r = 10 classification with fitted ensembles; and the inner
//! cross-validation's 3 × 3 × 3 grid of translation ensembles, by `fit_grid` and by 27 separate fits; and the
//! classification ensembles of the pipeline's inner folds, four λ at once.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use motionstyle_rbfnn::{
    ClassificationEnsemble, RbfNetwork, StyleSequences, TranslationEnsemble,
    TranslationEnsembleParams,
};
use ndarray::Array2;

/// Deterministic pseudo-random numbers in [0, 1) (a 64-bit LCG), so that inputs are the same on every run.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` gait-like trajectories of `m` frames: sums of two harmonics with random amplitudes and phases.
fn trajectories(rng: &mut Lcg, n: usize, m: usize, scale: f64) -> Array2<f64> {
    let mut out = Array2::zeros((n, m));
    for mut row in out.rows_mut() {
        let (a1, a2, p1, p2) = (
            1.0 + rng.next(),
            0.5 * rng.next(),
            6.0 * rng.next(),
            6.0 * rng.next(),
        );
        for (t, v) in row.iter_mut().enumerate() {
            let w = std::f64::consts::TAU * t as f64 / m as f64;
            *v = scale * (a1 * (w + p1).sin() + a2 * (2.0 * w + p2).sin());
        }
    }
    out
}

fn bench_train(c: &mut Criterion) {
    let mut g = c.benchmark_group("train");
    g.sample_size(10);
    for &(q, m) in &[(15, 60), (100, 120), (400, 200)] {
        let mut rng = Lcg(q as u64 * 31 + m as u64);
        let x = trajectories(&mut rng, q, m, 1.0);
        let t = trajectories(&mut rng, q, m, 2.0);
        let spread = (m as f64).sqrt();
        g.bench_with_input(
            BenchmarkId::new("cap10", format!("Q{q}_m{m}")),
            &(),
            |b, _| {
                b.iter(|| {
                    RbfNetwork::params(spread)
                        .max_neurons(10)
                        .fit(black_box(x.view()), black_box(t.view()))
                })
            },
        );
        // Regularised OLS without a bias, as the pipeline's residual networks train.
        g.bench_with_input(
            BenchmarkId::new("cap10_rols", format!("Q{q}_m{m}_lambda0.1")),
            &(),
            |b, _| {
                b.iter(|| {
                    RbfNetwork::params(spread)
                        .max_neurons(10)
                        .regularization(0.1)
                        .bias(false)
                        .fit(black_box(x.view()), black_box(t.view()))
                })
            },
        );
        g.bench_with_input(
            BenchmarkId::new("all_neurons", format!("Q{q}_m{m}")),
            &(),
            |b, _| {
                b.iter(|| RbfNetwork::params(spread).fit(black_box(x.view()), black_box(t.view())))
            },
        );
    }
    g.finish();
}

fn bench_predict(c: &mut Criterion) {
    let mut g = c.benchmark_group("predict_one");
    for &(q, m, neurons) in &[(100, 120, 10), (400, 200, 50)] {
        let mut rng = Lcg(7);
        let x = trajectories(&mut rng, q, m, 1.0);
        let t = trajectories(&mut rng, q, m, 2.0);
        let net = RbfNetwork::params((m as f64).sqrt())
            .max_neurons(neurons)
            .fit(x.view(), t.view())
            .unwrap();
        let probe = trajectories(&mut rng, 1, m, 1.0);
        let mut out = Array2::zeros((1, m));
        g.bench_with_input(
            BenchmarkId::new("network", format!("M{neurons}_m{m}")),
            &(),
            |b, _| b.iter(|| net.predict_into(black_box(probe.view()), out.view_mut())),
        );
    }
    g.finish();
}

fn bench_modes(c: &mut Criterion) {
    let (frames, dofs, pairs) = (120, 60, 30);
    let mut rng = Lcg(11);
    // Frames × DOFs in standard (row-major) layout, as the pipeline passes its sequences: `reversed_axes`
    // alone would leave them column-major.
    let make = |rng: &mut Lcg, scale: f64| {
        trajectories(rng, dofs, frames, scale)
            .reversed_axes()
            .as_standard_layout()
            .into_owned()
    };
    let neutral: Vec<Array2<f64>> = (0..pairs).map(|_| make(&mut rng, 1.0)).collect();
    let styled: Vec<Array2<f64>> = neutral.iter().map(|n| n.mapv(|v| 1.3 * v + 0.2)).collect();
    let tr = TranslationEnsemble::params(8.0)
        .fit(&neutral, &styled)
        .unwrap();
    let probe = make(&mut rng, 1.0);
    let mut out = Array2::zeros((frames, dofs));
    let mut scratch = tr.scratch();
    c.bench_function("translate/60dof_120frames_10neurons", |b| {
        b.iter(|| tr.predict_into(black_box(probe.view()), out.view_mut(), &mut scratch))
    });

    let r = 10;
    let styles: Vec<StyleSequences> = (0..2)
        .map(|s| {
            let seqs = (0..30).map(|_| {
                trajectories(&mut rng, r, frames, 1.0 + s as f64)
                    .reversed_axes()
                    .to_owned()
            });
            StyleSequences::new(format!("style{s}"), seqs.collect())
        })
        .collect();
    let cl = ClassificationEnsemble::params(8.0).fit(&styles).unwrap();
    let seq = trajectories(&mut rng, r, frames, 1.5)
        .reversed_axes()
        .as_standard_layout()
        .into_owned();
    c.bench_function("classify/2styles_r10_120frames_30seq", |b| {
        b.iter(|| cl.classify(black_box(seq.view())))
    });
}

/// The pipeline's inner cross-validation: a 3 × 3 × 3 grid of (spread, λ, cap) for 60-DOF residual networks
/// (no bias, regularised), Q = 100 pairs of 33 frames; one `fit_grid` against 27 separate fits.
fn bench_grid(c: &mut Criterion) {
    let (q, frames, dofs) = (100, 33, 60);
    let mut rng = Lcg(23);
    let make = |rng: &mut Lcg, scale: f64| {
        trajectories(rng, dofs, frames, scale)
            .reversed_axes()
            .as_standard_layout()
            .into_owned()
    };
    let neutral: Vec<Array2<f64>> = (0..q).map(|_| make(&mut rng, 1.0)).collect();
    // Residual-like targets: a nonlinear function of the input plus another trajectory.
    let styled: Vec<Array2<f64>> = neutral
        .iter()
        .map(|n| n.mapv(|v| 0.3 * v * v - 0.1) + make(&mut rng, 0.2))
        .collect();
    let unit = (frames as f64).sqrt();
    let spreads = [0.5 * unit, unit, 2.0 * unit];
    let lambdas = [0.01 * q as f64, 0.1 * q as f64, q as f64];
    let caps = [5, 10, 20];
    let base = TranslationEnsemble::params(unit).bias(false);
    let mut g = c.benchmark_group("translation_grid");
    g.sample_size(10);
    g.bench_function("fit_grid/3x3x3_Q100_m33_60dof", |b| {
        b.iter(|| {
            base.fit_grid(
                black_box(&neutral),
                black_box(&styled),
                &spreads,
                &lambdas,
                &caps,
            )
        })
    });
    let mut separate: Vec<TranslationEnsembleParams> = Vec::new();
    for &s in &spreads {
        for &l in &lambdas {
            for &m in &caps {
                separate.push(
                    TranslationEnsemble::params(s)
                        .bias(false)
                        .regularization(l)
                        .max_neurons(m),
                );
            }
        }
    }
    g.bench_function("separate_fits/27_Q100_m33_60dof", |b| {
        b.iter(|| {
            separate
                .iter()
                .map(|p| p.fit(black_box(&neutral), black_box(&styled)))
                .collect::<Vec<_>>()
        })
    });
    g.finish();
}

/// Classification ensembles as the pipeline trains them in its inner folds: 2 styles of 130 cycles, 12 PC
/// trajectories of 30 frames, at most 20 neurons, the four candidate λ at once (one OLS sweep per network
/// and λ: the sweeps dominate `evaluate`).
fn bench_classification_fit(c: &mut Criterion) {
    let (r, frames, per_style) = (12, 30, 130);
    let mut rng = Lcg(29);
    let styles: Vec<StyleSequences> = (0..2)
        .map(|s| {
            let seqs = (0..per_style).map(|_| {
                trajectories(&mut rng, r, frames, 1.0 + 0.2 * s as f64)
                    .reversed_axes()
                    .as_standard_layout()
                    .into_owned()
            });
            StyleSequences::new(format!("style{s}"), seqs.collect())
        })
        .collect();
    let params = ClassificationEnsemble::params(8.0)
        .max_neurons(20)
        .check()
        .unwrap();
    let lambdas = [0.0, 0.13, 1.3, 13.0];
    c.bench_function(
        "classification_fit/2x130seq_r12_30frames_cap20_4lambdas",
        |b| b.iter(|| params.fit_lambdas(black_box(&styles), &lambdas).unwrap()),
    );
}

criterion_group!(
    benches,
    bench_train,
    bench_predict,
    bench_modes,
    bench_grid,
    bench_classification_fit
);
criterion_main!(benches);
