//! Checks of deserialised models: a network or an ensemble read from a file holds what training would have
//! made, so that using it cannot panic and cannot silently compute with nonsense.

use crate::ensemble::{RbfEnsemble, member_error};
use crate::error::{RbfError, Result, check_finite, check_len};
use crate::kernel::width_from_spread;
use crate::{ClassificationEnsemble, RbfNetwork, TranslationEnsemble};

impl RbfNetwork {
    /// Checks the network's own invariants: centres (neurons × inputs), weights (neurons × outputs) and bias
    /// (outputs) agree in shape, every value is finite, the spread is finite and > 0, and the width is the one
    /// the spread gives ([`width_from_spread`]).
    ///
    /// Deserialisation already checks the shapes and the spread; this also covers the values, for a model read
    /// from a file.
    ///
    /// # Errors
    /// [`RbfError::ShapeMismatch`], [`RbfError::InvalidSpread`], [`RbfError::NonFinite`] (naming `centres`,
    /// `weights` or `bias`), [`RbfError::InvalidModel`] for a width that does not match the spread.
    pub fn validate(&self) -> Result<()> {
        check_len(
            "weights: rows (neurons)",
            self.centres().nrows(),
            self.weights().nrows(),
        )?;
        check_len(
            "bias: length (outputs)",
            self.weights().ncols(),
            self.bias().len(),
        )?;
        let spread = self.spread();
        let expected = width_from_spread(spread)?;
        let width = self.width();
        // Training stores exactly `width_from_spread(spread)`; allow rounding from other writers.
        if !(width.is_finite() && (width - expected).abs() <= 1e-12 * expected) {
            return Err(RbfError::InvalidModel {
                what: "width".into(),
                reason: format!("{width} does not match spread {spread} (width {expected})"),
            });
        }
        check_finite("centres", self.centres())?;
        check_finite("weights", self.weights())?;
        check_finite("bias", self.bias().insert_axis(ndarray::Axis(0)))
    }
}

/// Every member validated and `inputs` → `outputs`, errors naming the member as `name(k)` does.
fn validate_members(
    ensemble: &RbfEnsemble,
    inputs: usize,
    outputs: usize,
    name: &dyn Fn(usize) -> String,
) -> Result<()> {
    for (k, net) in ensemble.members().iter().enumerate() {
        net.validate()
            .and_then(|()| net.fits(inputs, outputs))
            .map_err(|e| member_error(name(k), e))?;
    }
    Ok(())
}

impl ClassificationEnsemble {
    /// Checks the ensemble's invariants after deserialisation: at least two styles with distinct, non-empty
    /// labels; at least one frame and two components per sequence; one ensemble per style, each with one
    /// member per component after the first; and every member a valid network mapping `frames` values of C₁ to
    /// `frames` values of its component.
    ///
    /// # Errors
    /// [`RbfError::SingleClass`], [`RbfError::DuplicateLabel`], [`RbfError::Empty`] (an empty label or no
    /// frame), [`RbfError::TooFewComponents`], [`RbfError::ShapeMismatch`], and a member's error wrapped in
    /// [`RbfError::Member`] naming the style and the member.
    pub fn validate(&self) -> Result<()> {
        let labels = self.labels();
        if labels.len() < 2 {
            return Err(RbfError::SingleClass {
                classes: labels.len(),
            });
        }
        for (i, l) in labels.iter().enumerate() {
            if l.is_empty() {
                return Err(RbfError::Empty {
                    what: format!("label {i}"),
                });
            }
            if labels.iter().take(i).any(|o| o == l) {
                return Err(RbfError::DuplicateLabel { label: l.clone() });
            }
        }
        if self.frames() == 0 {
            return Err(RbfError::Empty {
                what: "sequence frames".into(),
            });
        }
        if self.components() < 2 {
            return Err(RbfError::TooFewComponents {
                components: self.components(),
            });
        }
        let styles = (0..).map_while(|i| self.style(i)).count();
        check_len("ensemble: styles", labels.len(), styles)?;
        for (tau, label) in labels.iter().enumerate() {
            let Some(ens) = self.style(tau) else { break };
            check_len(
                &format!("style `{label}`: members (components − 1)"),
                self.components() - 1,
                ens.len(),
            )?;
            validate_members(ens, self.frames(), self.frames(), &|k| {
                format!("style `{label}` member {k}")
            })?;
        }
        Ok(())
    }
}

impl TranslationEnsemble {
    /// Checks the ensemble's invariants after deserialisation: at least one frame and one DOF, one network per
    /// DOF, each a valid network mapping `frames` values to `frames` values.
    ///
    /// # Errors
    /// [`RbfError::Empty`], [`RbfError::ShapeMismatch`], and a network's error wrapped in [`RbfError::Member`]
    /// naming the DOF.
    pub fn validate(&self) -> Result<()> {
        if self.frames() == 0 {
            return Err(RbfError::Empty {
                what: "sequence frames".into(),
            });
        }
        if self.dofs() == 0 {
            return Err(RbfError::Empty {
                what: "sequence DOFs".into(),
            });
        }
        check_len("networks: count (DOFs)", self.dofs(), self.ensemble().len())?;
        validate_members(self.ensemble(), self.frames(), self.frames(), &|j| {
            format!("DOF {j}")
        })
    }
}

#[cfg(test)]
mod tests {
    use ndarray::{Array1, Array2, array};
    use serde_json::{Value, json};

    use super::*;
    use crate::StyleSequences;

    fn network() -> RbfNetwork {
        let x = array![[0.0], [1.0], [2.0], [3.0]];
        let t = array![[0.0], [1.0], [0.0], [1.0]];
        RbfNetwork::params(1.0).fit(x.view(), t.view()).unwrap()
    }

    /// `value` with `edit` applied, read back as a `T`.
    fn edited<T: serde::Serialize + serde::de::DeserializeOwned>(
        value: &T,
        edit: impl FnOnce(&mut Value),
    ) -> T {
        let mut v = serde_json::to_value(value).unwrap();
        edit(&mut v);
        serde_json::from_value(v).unwrap()
    }

    #[test]
    fn trained_network_is_valid() {
        network().validate().unwrap();
        RbfNetwork::constant(3, Array1::zeros(2), 0.5)
            .unwrap()
            .validate()
            .unwrap();
    }

    #[test]
    fn network_width_must_match_spread() {
        let bad = edited(&network(), |v| v["width"] = json!(123.0));
        assert!(matches!(bad.validate(), Err(RbfError::InvalidModel { .. })));
    }

    fn classifier() -> ClassificationEnsemble {
        let seq =
            |k: f64| Array2::from_shape_fn((6, 3), |(t, c)| (t as f64 * (c as f64 + k)).sin());
        let groups = vec![
            StyleSequences::new("a", vec![seq(0.0), seq(0.1)]),
            StyleSequences::new("b", vec![seq(1.0), seq(1.1)]),
        ];
        ClassificationEnsemble::params(1.0)
            .max_neurons(2)
            .fit(&groups)
            .unwrap()
    }

    #[test]
    fn trained_classifier_is_valid() {
        classifier().validate().unwrap();
    }

    #[test]
    fn classifier_damage_is_found() {
        let c = classifier();
        let dup = edited(&c, |v| v["labels"] = json!(["a", "a"]));
        assert!(matches!(
            dup.validate(),
            Err(RbfError::DuplicateLabel { .. })
        ));
        let one = edited(&c, |v| {
            v["labels"] = json!(["a"]);
        });
        assert!(matches!(one.validate(), Err(RbfError::SingleClass { .. })));
        let frames = edited(&c, |v| v["frames"] = json!(7));
        match frames.validate() {
            Err(RbfError::Member { member, .. }) => {
                assert!(member.contains("style `a`"), "{member}")
            }
            other => panic!("{other:?}"),
        }
        let comps = edited(&c, |v| v["components"] = json!(4));
        assert!(matches!(
            comps.validate(),
            Err(RbfError::ShapeMismatch { .. })
        ));
        let styles = edited(&c, |v| {
            v["styles"].as_array_mut().unwrap().pop();
        });
        assert!(matches!(
            styles.validate(),
            Err(RbfError::ShapeMismatch { .. })
        ));
    }

    fn translator() -> TranslationEnsemble {
        let inputs: Vec<Array2<f64>> = (0..3)
            .map(|k| Array2::from_shape_fn((5, 2), |(t, j)| (t + j + k) as f64))
            .collect();
        let targets: Vec<Array2<f64>> = inputs.iter().map(|x| x * 2.0).collect();
        TranslationEnsemble::params(1.0)
            .max_neurons(2)
            .fit(&inputs, &targets)
            .unwrap()
    }

    #[test]
    fn translator_damage_is_found() {
        let t = translator();
        t.validate().unwrap();
        let dofs = edited(&t, |v| v["dofs"] = json!(3));
        assert!(matches!(
            dofs.validate(),
            Err(RbfError::ShapeMismatch { .. })
        ));
        let frames = edited(&t, |v| v["frames"] = json!(4));
        match frames.validate() {
            Err(RbfError::Member { member, .. }) => assert_eq!(member, "DOF 0"),
            other => panic!("{other:?}"),
        }
        let none = edited(&t, |v| v["frames"] = json!(0));
        assert!(matches!(none.validate(), Err(RbfError::Empty { .. })));
    }
}
