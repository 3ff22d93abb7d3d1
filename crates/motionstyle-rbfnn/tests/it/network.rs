//! Identities of a single network: interpolation, monotone MSE, duplicates, errors, serde, batch prediction.

use motionstyle_rbfnn::{RbfError, RbfNetwork, StopReason};
use ndarray::{Array2, array};

/// Q points in 2-D on a jittered grid, and two smooth outputs.
fn problem(q: usize) -> (Array2<f64>, Array2<f64>) {
    let x = Array2::from_shape_fn((q, 2), |(i, j)| {
        let t = i as f64;
        if j == 0 {
            (t * 0.37).sin() * 2.0
        } else {
            (t * 0.91).cos() * 1.5 + 0.01 * t
        }
    });
    let y = Array2::from_shape_fn((q, 2), |(i, j)| {
        let (a, b) = (x[[i, 0]], x[[i, 1]]);
        if j == 0 {
            (a * b).sin() + 0.3
        } else {
            a * a - b
        }
    });
    (x, y)
}

#[test]
fn every_centre_and_goal_zero_interpolates() {
    let (x, y) = problem(25);
    // Narrow units keep the kernel matrix well conditioned, so all 25 candidates bring a new direction.
    let net = RbfNetwork::params(0.3).fit(x.view(), y.view()).unwrap();
    assert_eq!(net.n_neurons(), 25);
    assert_eq!(net.report().stop_reason, StopReason::Exhausted);
    let mut sorted = net.report().selected.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, (0..25).collect::<Vec<_>>());
    let fit = net.predict(x.view()).unwrap();
    let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = (&fit - &y).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(err <= 1e-9 * scale, "interpolation error {err:e}");
}

#[test]
fn mse_never_increases_and_matches_the_fitted_network() {
    let (x, y) = problem(40);
    let net = RbfNetwork::params(0.8)
        .max_neurons(15)
        .fit(x.view(), y.view())
        .unwrap();
    let mse = &net.report().mse_after_each_neuron;
    assert_eq!(mse.len(), 15);
    assert_eq!(net.report().stop_reason, StopReason::MaxNeurons);
    assert!(mse[0] <= net.report().initial_mse * (1.0 + 1e-12));
    for w in mse.windows(2) {
        assert!(w[1] <= w[0] * (1.0 + 1e-10), "{mse:?}");
    }
    // The last incrementally tracked MSE is the MSE of the network actually fitted.
    let fit = net.predict(x.view()).unwrap();
    let direct = (&fit - &y).mapv(|e| e * e).mean().unwrap();
    assert!(
        (direct - mse[14]).abs() <= 1e-9 * direct,
        "{direct} vs {}",
        mse[14]
    );
}

#[test]
fn duplicated_centre_is_never_added() {
    // Three distinct inputs, the first repeated: at most three neurons can bring a new direction.
    let x = array![[0.0], [1.0], [2.5], [0.0]];
    let y = array![[1.0], [2.0], [0.5], [1.2]];
    let net = RbfNetwork::params(1.0).fit(x.view(), y.view()).unwrap();
    assert_eq!(net.n_neurons(), 3);
    assert_eq!(net.report().stop_reason, StopReason::NoNewDirection);
    let mut c: Vec<f64> = net.centres().iter().copied().collect();
    c.sort_by(f64::total_cmp);
    assert_eq!(c, vec![0.0, 1.0, 2.5]);
    // The two samples at x = 0 disagree: the least-squares fit goes through their mean.
    let at0 = net.predict(array![[0.0]].view()).unwrap()[[0, 0]];
    assert!((at0 - 1.1).abs() < 1e-9, "{at0}");
}

#[test]
fn chen_rule_can_select_the_bias_and_reports_it() {
    // A large constant offset: Chen's constant candidate explains most of the energy and comes first.
    let x = Array2::from_shape_fn((30, 1), |(i, _)| i as f64 / 29.0);
    let y = x.mapv(|v| 10.0 + 0.1 * (6.0 * v).sin());
    let net = RbfNetwork::params(0.2)
        .rho(1e-6)
        .fit(x.view(), y.view())
        .unwrap();
    let bias = net.report().chen_bias.expect("bias selected");
    assert_eq!(bias.after_neurons, 0);
    // Measured: error reduction 0.99995, bias 9.9866 (the neurons take the sine's small mean).
    assert!(
        bias.error_reduction > 0.9999,
        "error reduction {}",
        bias.error_reduction
    );
    assert!(
        (net.bias()[0] - 10.0).abs() < 0.02,
        "bias {}",
        net.bias()[0]
    );
    assert_eq!(net.report().selected.len(), net.n_neurons());
    assert_eq!(net.report().stop_reason, StopReason::Goal);
}

#[test]
fn bad_parameters_and_data_are_typed_errors() {
    let (x, y) = problem(5);
    let fit = |p: motionstyle_rbfnn::RbfNetworkParams| p.fit(x.view(), y.view());
    assert!(matches!(
        fit(RbfNetwork::params(0.0)),
        Err(RbfError::InvalidSpread { .. })
    ));
    assert!(matches!(
        fit(RbfNetwork::params(-1.0)),
        Err(RbfError::InvalidSpread { .. })
    ));
    assert!(matches!(
        fit(RbfNetwork::params(f64::NAN)),
        Err(RbfError::InvalidSpread { .. })
    ));
    assert!(matches!(
        fit(RbfNetwork::params(1.0).goal(-1.0)),
        Err(RbfError::InvalidGoal { .. })
    ));
    assert!(matches!(
        fit(RbfNetwork::params(1.0).rho(1.5)),
        Err(RbfError::InvalidRho { .. })
    ));
    assert!(matches!(
        fit(RbfNetwork::params(1.0).max_neurons(0)),
        Err(RbfError::InvalidMaxNeurons { .. })
    ));
    let mut bad = x.clone();
    bad[[3, 1]] = f64::NAN;
    let e = RbfNetwork::params(1.0)
        .fit(bad.view(), y.view())
        .unwrap_err();
    assert!(
        matches!(e, RbfError::NonFinite { row: 3, col: 1, ref what, .. } if what == "inputs"),
        "{e}"
    );
    let short = y.slice(ndarray::s![..4, ..]);
    assert!(matches!(
        RbfNetwork::params(1.0).fit(x.view(), short),
        Err(RbfError::ShapeMismatch { .. })
    ));
    let empty = Array2::<f64>::zeros((0, 2));
    assert!(matches!(
        RbfNetwork::params(1.0).fit(empty.view(), empty.view()),
        Err(RbfError::Empty { .. })
    ));
    let net = RbfNetwork::params(1.0).fit(x.view(), y.view()).unwrap();
    assert!(matches!(
        net.predict(array![[1.0, 2.0, 3.0]].view()),
        Err(RbfError::ShapeMismatch { .. })
    ));
}

#[test]
fn serde_round_trip_is_bit_exact() {
    let (x, y) = problem(30);
    let net = RbfNetwork::params(0.7)
        .goal(1e-3)
        .fit(x.view(), y.view())
        .unwrap();
    let json = serde_json::to_string(&net).unwrap();
    let back: RbfNetwork = serde_json::from_str(&json).unwrap();
    let bits = |n: &RbfNetwork| -> Vec<u64> {
        n.centres()
            .iter()
            .chain(n.weights().iter())
            .chain(n.bias().iter())
            .map(|v| v.to_bits())
            .collect()
    };
    assert_eq!(bits(&back), bits(&net));
    assert_eq!(back, net);
    assert_eq!(serde_json::to_string(&back).unwrap(), json);
}

#[test]
fn corrupt_serialised_shapes_are_rejected() {
    let (x, y) = problem(10);
    let net = RbfNetwork::params(0.7)
        .max_neurons(3)
        .fit(x.view(), y.view())
        .unwrap();
    let mut v: serde_json::Value = serde_json::to_value(&net).unwrap();
    v["bias"]["dim"] = serde_json::json!([1]);
    v["bias"]["data"] = serde_json::json!([0.0]);
    // The shape check of `TryFrom<RawNetwork>` is what refuses it (its `RbfError::ShapeMismatch`, as serde's message).
    let e = serde_json::from_value::<RbfNetwork>(v)
        .unwrap_err()
        .to_string();
    let want = format!("bias: length (outputs): expected {}, got 1", y.ncols());
    assert!(e.contains(&want), "{e}");
}

#[test]
fn predict_into_matches_predict_on_strided_views() {
    let (x, y) = problem(30);
    let net = RbfNetwork::params(0.7)
        .max_neurons(8)
        .fit(x.view(), y.view())
        .unwrap();
    let want = net.predict(x.view()).unwrap();
    // Fortran-ordered inputs and outputs take the general path; results must agree to rounding.
    let xf = x.t().as_standard_layout().into_owned().reversed_axes();
    let mut out = Array2::<f64>::zeros((30, 2))
        .reversed_axes()
        .as_standard_layout()
        .into_owned()
        .reversed_axes();
    net.predict_into(xf.view(), out.view_mut()).unwrap();
    let err = (&out - &want).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(err < 1e-12, "{err:e}");
}

#[test]
fn newrb_checks_the_goal_only_from_the_second_neuron() {
    // The targets are one Gaussian unit centred on sample 4 plus a constant: a single neuron with the bias
    // fits them exactly, yet newrb goes on to a second neuron before it looks at the goal.
    let spread = 0.5;
    let b = motionstyle_rbfnn::width_from_spread(spread).unwrap();
    let x = Array2::from_shape_fn((9, 1), |(i, _)| i as f64 * 0.25);
    let y = x.mapv(|v| 0.7 + 2.0 * (-(b * (v - 1.0)).powi(2)).exp());
    let net = RbfNetwork::params(spread)
        .goal(1e-6)
        .fit(x.view(), y.view())
        .unwrap();
    let rep = net.report();
    assert_eq!(rep.selected[0], 4);
    assert!(rep.mse_after_each_neuron[0] < 1e-20);
    assert_eq!(rep.selected.len(), 2);
    assert_eq!(rep.stop_reason, StopReason::Goal);
}

#[test]
fn checked_parameters_train_as_the_one_call_does_and_refuse_as_it_does() {
    let (x, t) = problem(30);
    let params = RbfNetwork::params(0.8).max_neurons(6).regularization(1e-3);
    let valid = params.check().expect("valid");
    // One check, many fits: each the same network as the checking call's, to the bit.
    for q in [12, 30] {
        let (xs, ts) = (x.slice(ndarray::s![..q, ..]), t.slice(ndarray::s![..q, ..]));
        assert_eq!(valid.fit(xs, ts).unwrap(), params.fit(xs, ts).unwrap());
    }
    assert_eq!(valid.spread(), 0.8);
    let bad = RbfNetwork::params(0.8).regularization(-1.0);
    assert!(matches!(
        bad.check(),
        Err(RbfError::InvalidRegularization { .. })
    ));
    assert!(matches!(
        bad.fit(x.view(), t.view()),
        Err(RbfError::InvalidRegularization { .. })
    ));
}
