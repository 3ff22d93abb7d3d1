//! Malformed and extreme inputs (issue 14, "no panic, no silent wrong answer"): every public entry point, given
//! bad data or bad parameters, returns the specific typed error.

use motionstyle_rbfnn::{
    ClassificationEnsemble, OlsOptions, OlsRule, RbfEnsemble, RbfError, RbfNetwork, StyleSequences,
    TranslationEnsemble, forward_ols, gaussian_design, majority_vote, width_from_spread,
};
use ndarray::{Array1, Array2, ArrayView2};

/// frames × components of phase-shifted sines.
fn sequence(frames: usize, components: usize, phase: f64) -> Array2<f64> {
    Array2::from_shape_fn((frames, components), |(t, c)| {
        ((t as f64 * 0.3 + phase) * (c + 1) as f64).sin()
    })
}

fn with(mut x: Array2<f64>, at: (usize, usize), v: f64) -> Array2<f64> {
    x[at] = v;
    x
}

fn styles(shapes: &[(&str, usize, usize)]) -> Vec<StyleSequences> {
    shapes
        .iter()
        .enumerate()
        .map(|(k, &(label, frames, components))| {
            let seqs = (0..2).map(|n| sequence(frames, components, (2 * k + n) as f64 * 0.5));
            StyleSequences::new(label, seqs.collect())
        })
        .collect()
}

fn shape(what: &str, expected: usize, got: usize) -> RbfError {
    RbfError::ShapeMismatch {
        what: what.into(),
        expected,
        got,
    }
}

fn empty(what: &str) -> RbfError {
    RbfError::Empty { what: what.into() }
}

type Case<'a> = (
    &'a str,
    Box<dyn Fn() -> Result<(), RbfError> + 'a>,
    RbfError,
);

#[test]
fn malformed_inputs_get_their_specific_error() {
    let x = Array2::from_shape_fn((21, 1), |(i, _)| -1.0 + 0.1 * i as f64);
    let y = x.mapv(|v| (3.0 * v).sin());
    let net = RbfNetwork::params(0.4).fit(x.view(), y.view()).unwrap();
    let fit = |p: motionstyle_rbfnn::RbfNetworkParams| p.fit(x.view(), y.view()).map(drop);
    let fit_xy =
        |x: Array2<f64>, y: Array2<f64>| RbfNetwork::params(0.4).fit(x.view(), y.view()).map(drop);
    let classifier = ClassificationEnsemble::params(0.5)
        .fit(&styles(&[("a", 10, 3), ("b", 10, 3)]))
        .unwrap();
    let classify = |s: &[(&str, usize, usize)]| {
        ClassificationEnsemble::params(0.5)
            .fit(&styles(s))
            .map(drop)
    };
    let neutral = vec![sequence(10, 4, 0.0), sequence(10, 4, 0.3)];
    let stylistic = vec![sequence(10, 4, 1.0), sequence(10, 4, 1.3)];
    let translator = TranslationEnsemble::params(0.5)
        .fit(&neutral, &stylistic)
        .unwrap();
    let grid = |spreads: &[f64], caps: &[usize]| {
        TranslationEnsemble::params(0.5)
            .fit_grid(&neutral, &stylistic, spreads, &[0.0], caps)
            .map(drop)
    };
    let no_problems: [(ArrayView2<'_, f64>, ArrayView2<'_, f64>); 0] = [];
    let cases: Vec<Case<'_>> = vec![
        (
            "network: spread 0",
            Box::new(|| fit(RbfNetwork::params(0.0))),
            RbfError::InvalidSpread { spread: 0.0 },
        ),
        (
            "network: spread NaN",
            Box::new(|| fit(RbfNetwork::params(f64::NAN))),
            RbfError::InvalidSpread { spread: f64::NAN },
        ),
        (
            "network: goal infinite",
            Box::new(|| fit(RbfNetwork::params(0.4).goal(f64::INFINITY))),
            RbfError::InvalidGoal {
                goal: f64::INFINITY,
            },
        ),
        (
            "network: goal negative",
            Box::new(|| fit(RbfNetwork::params(0.4).goal(-1.0))),
            RbfError::InvalidGoal { goal: -1.0 },
        ),
        (
            "network: rho NaN",
            Box::new(|| fit(RbfNetwork::params(0.4).rho(f64::NAN))),
            RbfError::InvalidRho { rho: f64::NAN },
        ),
        (
            "network: zero neurons",
            Box::new(|| fit(RbfNetwork::params(0.4).max_neurons(0))),
            RbfError::InvalidMaxNeurons { max_neurons: 0 },
        ),
        (
            "network: new-direction tolerance 1",
            Box::new(|| fit(RbfNetwork::params(0.4).min_direction(1.0))),
            RbfError::InvalidTolerance { tolerance: 1.0 },
        ),
        (
            "network: lambda negative",
            Box::new(|| fit(RbfNetwork::params(0.4).regularization(-1.0))),
            RbfError::InvalidRegularization { lambda: -1.0 },
        ),
        (
            "network: no samples",
            Box::new(|| fit_xy(Array2::zeros((0, 1)), Array2::zeros((0, 1)))),
            empty("inputs"),
        ),
        (
            "network: targets without columns",
            Box::new(|| fit_xy(Array2::zeros((3, 1)), Array2::zeros((3, 0)))),
            empty("targets"),
        ),
        (
            "network: NaN input",
            Box::new(|| fit_xy(with(x.clone(), (4, 0), f64::NAN), y.clone())),
            RbfError::NonFinite {
                what: "inputs".into(),
                row: 4,
                col: 0,
                value: f64::NAN,
            },
        ),
        (
            "network: predict with another input width",
            Box::new(|| net.predict(Array2::zeros((2, 3)).view()).map(drop)),
            shape("inputs: columns", 1, 3),
        ),
        (
            // a NaN input came out as NaN outputs
            "network: predict a NaN",
            Box::new(|| {
                net.predict(with(Array2::zeros((3, 1)), (2, 0), f64::NAN).view())
                    .map(drop)
            }),
            RbfError::NonFinite {
                what: "inputs".into(),
                row: 2,
                col: 0,
                value: f64::NAN,
            },
        ),
        (
            // an infinite input read as "far from every centre": activation 0
            "network: max_activation of infinity",
            Box::new(|| {
                net.max_activation(Array1::from_elem(1, f64::INFINITY).view())
                    .map(drop)
            }),
            RbfError::NonFinite {
                what: "x".into(),
                row: 0,
                col: 0,
                value: f64::INFINITY,
            },
        ),
        (
            "network: constant without outputs",
            Box::new(|| RbfNetwork::constant(1, Array1::zeros(0), 1.0).map(drop)),
            empty("bias"),
        ),
        (
            "vote: no classes",
            Box::new(|| majority_vote(Array2::<f64>::zeros((2, 0)).view(), &[0u8; 0]).map(drop)),
            empty("classes"),
        ),
        (
            // a vote without voters named the first label the winner
            "vote: no voters",
            Box::new(|| majority_vote(Array2::<f64>::zeros((0, 2)).view(), &[0, 1]).map(drop)),
            empty("voters"),
        ),
        (
            "vote: labels of another length",
            Box::new(|| majority_vote(Array2::<f64>::zeros((1, 2)).view(), &[0]).map(drop)),
            shape("labels: length (classes)", 2, 1),
        ),
        (
            "ensemble: no problems",
            Box::new(|| RbfEnsemble::fit(&RbfNetwork::params(0.4), &no_problems).map(drop)),
            empty("problems"),
        ),
        (
            "classification: a single style",
            Box::new(|| classify(&[("a", 10, 3)])),
            RbfError::SingleClass { classes: 1 },
        ),
        (
            "classification: a label given twice",
            Box::new(|| classify(&[("a", 10, 3), ("a", 10, 3)])),
            RbfError::DuplicateLabel { label: "a".into() },
        ),
        (
            // it trained, but its model file was refused on reading
            "classification: an empty label",
            Box::new(|| classify(&[("a", 10, 3), ("", 10, 3)])),
            empty("label 1"),
        ),
        (
            "classification: a style without sequences",
            Box::new(|| {
                let mut s = styles(&[("a", 10, 3), ("b", 10, 3)]);
                s[1].sequences.clear();
                ClassificationEnsemble::params(0.5).fit(&s).map(drop)
            }),
            RbfError::EmptyClass { label: "b".into() },
        ),
        (
            "classification: one component",
            Box::new(|| classify(&[("a", 10, 1), ("b", 10, 1)])),
            RbfError::TooFewComponents { components: 1 },
        ),
        (
            "classification: sequences of different widths",
            Box::new(|| classify(&[("a", 10, 3), ("b", 10, 2)])),
            shape("style `b`, sequence 0: columns (components)", 3, 2),
        ),
        (
            "classification: a sequence of another length",
            Box::new(|| classifier.classify(sequence(9, 3, 0.0).view()).map(drop)),
            shape("sequence: rows (frames)", 10, 9),
        ),
        (
            // issue 14 category 3: every distance was ∞ and the vote fell to the label order
            "classification: components too large",
            Box::new(|| {
                classifier
                    .classify(sequence(10, 3, 0.2).mapv(|v| v * 1e300).view())
                    .map(drop)
            }),
            RbfError::NonFinite {
                what: "distances (components too large)".into(),
                row: 0,
                col: 0,
                value: f64::INFINITY,
            },
        ),
        (
            "translation: no sequences",
            Box::new(|| TranslationEnsemble::params(0.5).fit(&[], &[]).map(drop)),
            empty("neutral sequences"),
        ),
        (
            "translation: unpaired sequences",
            Box::new(|| {
                TranslationEnsemble::params(0.5)
                    .fit(&neutral, &stylistic[..1])
                    .map(drop)
            }),
            shape("stylistic: sequences", 2, 1),
        ),
        (
            "translation: predict with other DOFs",
            Box::new(|| translator.predict(sequence(10, 3, 0.0).view()).map(drop)),
            shape("neutral: columns (DOFs)", 4, 3),
        ),
        (
            "translation grid: no spreads",
            Box::new(|| grid(&[], &[1])),
            empty("spreads"),
        ),
        (
            "translation grid: a negative spread",
            Box::new(|| grid(&[0.5, -1.0], &[1])),
            RbfError::InvalidSpread { spread: -1.0 },
        ),
        (
            "translation grid: a cap of 0",
            Box::new(|| grid(&[0.5], &[3, 0])),
            RbfError::InvalidMaxNeurons { max_neurons: 0 },
        ),
        (
            "translation: networks for another DOF count",
            Box::new(|| TranslationEnsemble::from_networks(10, 4, vec![]).map(drop)),
            shape("networks: count (DOFs)", 4, 0),
        ),
        (
            "forward OLS: rho above 1",
            Box::new(|| {
                forward_ols(
                    x.view(),
                    y.view(),
                    &OlsOptions::new(OlsRule::Chen { rho: 2.0 }),
                )
                .map(drop)
            }),
            RbfError::InvalidRho { rho: 2.0 },
        ),
        // A width or spread that gives NaN activations (issue 14): refused by name, not computed with.
        (
            "gaussian design: width 0",
            Box::new(|| gaussian_design(x.view(), 0.0).map(drop)),
            RbfError::InvalidWidth { width: 0.0 },
        ),
        (
            "gaussian design: negative width",
            Box::new(|| gaussian_design(x.view(), -2.0).map(drop)),
            RbfError::InvalidWidth { width: -2.0 },
        ),
        (
            "gaussian design: NaN width",
            Box::new(|| gaussian_design(x.view(), f64::NAN).map(drop)),
            RbfError::InvalidWidth { width: f64::NAN },
        ),
        (
            "gaussian design: infinite width",
            Box::new(|| gaussian_design(x.view(), f64::INFINITY).map(drop)),
            RbfError::InvalidWidth {
                width: f64::INFINITY,
            },
        ),
        (
            "gaussian design: NaN input",
            Box::new(|| gaussian_design(with(x.clone(), (4, 0), f64::NAN).view(), 1.0).map(drop)),
            RbfError::NonFinite {
                what: "inputs".into(),
                row: 4,
                col: 0,
                value: f64::NAN,
            },
        ),
        (
            "width from spread: 0",
            Box::new(|| width_from_spread(0.0).map(drop)),
            RbfError::InvalidSpread { spread: 0.0 },
        ),
        (
            "width from spread: -inf",
            Box::new(|| width_from_spread(f64::NEG_INFINITY).map(drop)),
            RbfError::InvalidSpread {
                spread: f64::NEG_INFINITY,
            },
        ),
        (
            "width from spread: subnormal (width overflows)",
            Box::new(|| width_from_spread(1e-310).map(drop)),
            RbfError::InvalidSpread { spread: 1e-310 },
        ),
        (
            "network: subnormal spread (width overflows)",
            Box::new(|| fit(RbfNetwork::params(1e-310))),
            RbfError::InvalidSpread { spread: 1e-310 },
        ),
        (
            "network: constant with a subnormal spread",
            Box::new(|| RbfNetwork::constant(1, Array1::zeros(2), 1e-310).map(drop)),
            RbfError::InvalidSpread { spread: 1e-310 },
        ),
    ];
    for (name, run, want) in &cases {
        let got = run().expect_err(name);
        // NaN != NaN: compare the debug forms, which also show every field
        assert_eq!(format!("{got:?}"), format!("{want:?}"), "{name}");
    }
}
