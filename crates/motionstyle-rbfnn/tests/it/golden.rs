//! The golden vectors from MATLAB `newrb` and from Chen, Cowan & Grant's OLS (issue 5).

use motionstyle_rbfnn::{OlsOptions, OlsRule, RbfNetwork, StopReason, forward_ols};
use ndarray::Array2;
use serde_json::Value;

/// The golden vector `rel` under `../shared/golden`, or `None` (skipping, or failing under
/// `MOTIONSTYLE_REQUIRE_DATA=1`) when it is absent.
fn load(rel: &str) -> Option<Value> {
    let path = motionstyle_testdata::golden(rel)?;
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Some(serde_json::from_str(&text).unwrap())
}

/// A JSON list of lists as a matrix, rows as in the file.
fn matrix(v: &Value) -> Array2<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    let (r, c) = (rows.len(), rows[0].len());
    Array2::from_shape_fn((r, c), |(i, j)| rows[i][j])
}

fn vector(v: &Value) -> Vec<f64> {
    serde_json::from_value(v.clone()).unwrap()
}

fn indices(v: &Value) -> Vec<usize> {
    serde_json::from_value(v.clone()).unwrap()
}

fn assert_rel(what: &str, got: &[f64], want: &[f64], rel: f64) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= rel * w.abs(), "{what}[{k}]: {g} vs {w}");
    }
}

fn check_newrb(name: &str) {
    let Some(c) = load(&format!("newrb/{name}.json")) else {
        return;
    };
    let e = &c["expected"];
    let p = &c["params"];
    // The files are in MATLAB layout (columns = samples); the crate wants rows = samples.
    let inputs = matrix(&c["inputs"]).reversed_axes();
    let targets = matrix(&c["targets"]).reversed_axes();
    let mut params =
        RbfNetwork::params(p["spread"].as_f64().unwrap()).goal(p["goal_mse"].as_f64().unwrap());
    if let Some(mn) = p["max_neurons"].as_u64() {
        params = params.max_neurons(mn as usize);
    }
    let net = params.fit(inputs.view(), targets.view()).unwrap();
    let rep = net.report();
    assert_eq!(
        rep.selected,
        indices(&e["selected_training_columns_in_order"]),
        "{name}: order"
    );
    assert_eq!(rep.stop_reason, StopReason::Goal, "{name}");
    let b = e["hidden_width_b"].as_f64().unwrap();
    assert!(
        (net.width() - b).abs() <= 4.0 * f64::EPSILON * b,
        "{name}: width"
    );
    assert_rel(
        &format!("{name}: mse"),
        &rep.mse_after_each_neuron,
        &vector(&e["mse_after_each_neuron"]),
        1e-6,
    );
    assert_rel(
        &format!("{name}: initial mse"),
        &[rep.initial_mse],
        &[e["initial_mse"].as_f64().unwrap()],
        1e-9,
    );
    let w = matrix(&e["output_weights"]).reversed_axes();
    assert_eq!(net.weights().dim(), w.dim(), "{name}: weight shape");
    assert_rel(
        &format!("{name}: weights"),
        &net.weights().iter().copied().collect::<Vec<_>>(),
        &w.iter().copied().collect::<Vec<_>>(),
        1e-6,
    );
    assert_rel(
        &format!("{name}: bias"),
        &net.bias().to_vec(),
        &vector(&e["output_bias"]),
        1e-6,
    );
    let probe = matrix(&e["probe_inputs"]).reversed_axes();
    let want = matrix(&e["probe_outputs"]).reversed_axes();
    let got = net.predict(probe.view()).unwrap();
    let err = (&got - &want).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(err <= 1e-6, "{name}: probe outputs off by {err:e}");
}

#[test]
fn newrb_sine_1d() {
    check_newrb("sine_1d");
}

#[test]
fn newrb_three_in_two_out() {
    check_newrb("three_in_two_out");
}

#[test]
fn chen_sine_with_bias_candidate() {
    let Some(c) = load("ols_chen/sine_with_bias_candidate.json") else {
        return;
    };
    let e = &c["expected"];
    let cand = matrix(&c["candidates"]);
    let d = vector(&c["desired"]);
    let desired = Array2::from_shape_vec((d.len(), 1), d).unwrap();
    let rho = c["params"]["rho"].as_f64().unwrap();
    let sel = forward_ols(
        cand.view(),
        desired.view(),
        &OlsOptions::new(OlsRule::Chen { rho }),
    )
    .unwrap();
    assert_eq!(sel.selected, indices(&e["selected_columns_in_order"]));
    assert_eq!(sel.stop_reason, StopReason::Goal);
    assert_rel(
        "chen err",
        &sel.error_reduction,
        &vector(&e["error_reduction_ratios"]),
        1e-6,
    );
    assert_rel(
        "chen weights",
        &sel.weights.column(0).to_vec(),
        &vector(&e["weights"]),
        1e-6,
    );
    assert!(sel.bias.iter().all(|&b| b == 0.0));
}

#[test]
fn chen_rule_through_the_network_matches_the_golden_selection() {
    // The golden candidates are the Gaussian design of x = -1:0.05:1 with spread 0.3, plus a constant column:
    // exactly what the network builds under the ρ rule.
    let Some(c) = load("ols_chen/sine_with_bias_candidate.json") else {
        return;
    };
    let e = &c["expected"];
    let x = Array2::from_shape_fn((41, 1), |(i, _)| -1.0 + 0.05 * i as f64);
    let cand = matrix(&c["candidates"]);
    let design = motionstyle_rbfnn::gaussian_design(
        x.view(),
        motionstyle_rbfnn::width_from_spread(0.3).unwrap(),
    )
    .unwrap();
    let err = (&design - &cand.slice(ndarray::s![.., ..41]))
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(err < 1e-12, "design differs by {err:e}");
    let d = vector(&c["desired"]);
    let t = Array2::from_shape_vec((41, 1), d).unwrap();
    let net = RbfNetwork::params(0.3)
        .rho(c["params"]["rho"].as_f64().unwrap())
        .fit(x.view(), t.view())
        .unwrap();
    assert_eq!(
        net.report().selected,
        indices(&e["selected_columns_in_order"])
    );
    assert!(net.report().chen_bias.is_none());
    assert_rel(
        "chen weights",
        &net.weights().column(0).to_vec(),
        &vector(&e["weights"]),
        1e-6,
    );
}
