//! Classification mode (§6, eq. 10): one ensemble per style; network i of style τ maps the first principal
//! component's coefficient trajectory C₁ to C_i; each component votes for the style that predicts it best.

use ndarray::{Array2, ArrayView2};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::ensemble::{RbfEnsemble, majority_vote_into, non_empty, train_all};
use crate::error::{RbfError, Result, check_finite, check_len};
use crate::network::{Design, RbfNetwork, RbfNetworkParams};
use crate::translation::stack_column;

/// The training sequences of one style: each is m × r, rows = frames, column k = the coefficient trajectory
/// C_{k+1} of principal component k + 1 (so column 0 is C₁).
#[derive(Debug, Clone, PartialEq)]
pub struct StyleSequences {
    /// The style's name; labels order the final tie-break.
    pub label: String,
    /// The style's sequences, all of the same shape.
    pub sequences: Vec<Array2<f64>>,
}

impl StyleSequences {
    /// One style's sequences.
    pub fn new(label: impl Into<String>, sequences: Vec<Array2<f64>>) -> Self {
        Self {
            label: label.into(),
            sequences,
        }
    }
}

/// Parameters of a [`ClassificationEnsemble`]: those of every member network.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassificationEnsembleParams {
    network: RbfNetworkParams,
}

checked_params! {
    /// [`ClassificationEnsembleParams`] that [`ClassificationEnsembleParams::check`] accepted: trains a
    /// [`ClassificationEnsemble`] with [`ValidClassificationEnsembleParams::fit`].
    ValidClassificationEnsembleParams(ClassificationEnsembleParams)
}

/// One RBF ensemble per style (§6 classification mode).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassificationEnsemble {
    labels: Vec<String>,
    frames: usize,
    components: usize,
    styles: Vec<RbfEnsemble>,
}

/// The verdict on one sequence. The default is an empty verdict for [`ClassificationEnsemble::classify_into`]
/// to fill.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Classification {
    /// Votes per style (in the order the styles were given at fit time).
    pub votes: Vec<usize>,
    /// Index of the winning style.
    pub winner: usize,
    /// Label of the winning style.
    pub label: String,
    /// (r − 1) × K: entry `[i, τ]` is the L2 distance between style τ's prediction of C_{i+2} and the
    /// sequence's own C_{i+2}.
    pub distances: Array2<f64>,
    /// Each style's distances summed over the components (the first tie-break).
    pub summed_distance: Vec<f64>,
}

impl ClassificationEnsemble {
    /// Parameters with member networks of the given `spread`; the other network parameters keep
    /// [`RbfNetwork::params`]'s defaults (newrb rule, goal 0, no cap).
    pub fn params(spread: f64) -> ClassificationEnsembleParams {
        ClassificationEnsembleParams {
            network: RbfNetwork::params(spread),
        }
    }

    /// Style labels, in the order given at fit time.
    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    /// Frames m per sequence.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Components r per sequence.
    pub fn components(&self) -> usize {
        self.components
    }

    /// Style τ's ensemble: member i maps C₁ to C_{i+2}.
    pub fn style(&self, index: usize) -> Option<&RbfEnsemble> {
        self.styles.get(index)
    }

    /// Classifies one sequence (m × r, as at fit time) by eq. 10: for each component i = 2..r, the style whose
    /// network predicts C_i from C₁ nearest (L2) to the sequence's C_i gets a vote; see [`majority_vote`](crate::majority_vote) for
    /// the tie-breaks.
    ///
    /// # Errors
    /// [`RbfError::ShapeMismatch`] for another shape; [`RbfError::NonFinite`] for a non-finite value, or
    /// for a distance that overflows (components near `f64::MAX`, named "distances", row the component
    /// i of C_{i+2}, column the style).
    pub fn classify(&self, sequence: ArrayView2<'_, f64>) -> Result<Classification> {
        let mut out = Classification::default();
        self.classify_into(sequence, &mut ClassificationScratch::default(), &mut out)?;
        Ok(out)
    }

    /// [`ClassificationEnsemble::classify`] into `out` (the same verdict, to the bit), reusing its buffers and
    /// `scratch`'s: classifying many sequences with one pair allocates nothing once the first has been seen.
    ///
    /// # Errors
    /// As [`ClassificationEnsemble::classify`]; `out` is then unspecified (but safe to reuse).
    pub fn classify_into(
        &self,
        sequence: ArrayView2<'_, f64>,
        scratch: &mut ClassificationScratch,
        out: &mut Classification,
    ) -> Result<()> {
        check_len("sequence: rows (frames)", self.frames, sequence.nrows())?;
        check_len(
            "sequence: columns (components)",
            self.components,
            sequence.ncols(),
        )?;
        check_finite("sequence", sequence)?;
        if self.components < 2 {
            return Err(RbfError::TooFewComponents {
                components: self.components,
            });
        }
        let ClassificationScratch { c1, pred, sorted } = scratch;
        c1.clear();
        c1.extend(sequence.column(0).iter().copied());
        pred.clear();
        pred.resize(self.frames, 0.0);
        let shape = (self.components - 1, self.styles.len());
        if out.distances.dim() != shape {
            out.distances = Array2::zeros(shape);
        }
        check_len("ensemble: styles", self.labels.len(), self.styles.len())?;
        for (tau, (ens, mut column)) in self
            .styles
            .iter()
            .zip(out.distances.columns_mut())
            .enumerate()
        {
            check_len(
                "ensemble: members (components)",
                self.components - 1,
                ens.len(),
            )?;
            // Voter i compares its prediction with component C_{i+2}, column i + 1 of the sequence.
            let voters = ens
                .members()
                .iter()
                .zip(sequence.columns().into_iter().skip(1));
            for (i, ((net, actual), d)) in voters.zip(column.iter_mut()).enumerate() {
                // A deserialised ensemble may be inconsistent; this is O(1) per network.
                net.fits(self.frames, self.frames)?;
                net.predict_slice(c1, pred);
                let d2: f64 = pred
                    .iter()
                    .zip(actual)
                    .map(|(p, a)| (p - a) * (p - a))
                    .sum();
                // Finite components can still overflow here (values near 1e300 square to ∞); with every
                // distance ∞ the vote would fall to the tie-break on labels.
                if !d2.is_finite() {
                    return Err(RbfError::NonFinite {
                        what: "distances (components too large)".into(),
                        row: i,
                        col: tau,
                        value: d2,
                    });
                }
                *d = d2.sqrt();
            }
        }
        let winner = majority_vote_into(
            out.distances.view(),
            &self.labels,
            sorted,
            &mut out.votes,
            &mut out.summed_distance,
        )?;
        // `majority_vote` names one of its K = labels.len() classes.
        let label = self
            .labels
            .get(winner)
            .ok_or_else(|| RbfError::ShapeMismatch {
                what: "labels: winner".into(),
                expected: winner + 1,
                got: self.labels.len(),
            })?;
        out.winner = winner;
        out.label.clone_from(label);
        Ok(())
    }
}

/// Reusable buffers of [`ClassificationEnsemble::classify_into`]: the sequence's C₁, one network's prediction
/// and the vote's sorted distances (m + m + V doubles).
#[derive(Debug, Clone, Default)]
pub struct ClassificationScratch {
    c1: Vec<f64>,
    pred: Vec<f64>,
    sorted: Vec<f64>,
}

impl ClassificationEnsembleParams {
    /// MSE goal of every network (the paper's η; default 0).
    pub fn goal(mut self, goal: f64) -> Self {
        self.network = self.network.goal(goal);
        self
    }

    /// Neuron cap of every network (default: none).
    pub fn max_neurons(mut self, max_neurons: usize) -> Self {
        self.network = self.network.max_neurons(max_neurons);
        self
    }

    /// Regularisation λ of every network ([`RbfNetworkParams::regularization`]; default 0: plain OLS).
    pub fn regularization(mut self, lambda: f64) -> Self {
        self.network = self.network.regularization(lambda);
        self
    }

    /// Replaces the member networks' parameters altogether (default `RbfNetwork::params(spread)`).
    pub fn network(mut self, network: RbfNetworkParams) -> Self {
        self.network = network;
        self
    }

    /// The member networks' parameters.
    pub fn network_params(&self) -> &RbfNetworkParams {
        &self.network
    }

    /// Validates the parameters (its networks'), once: the result trains without checking them again.
    ///
    /// # Errors
    /// As [`RbfNetworkParams::check`].
    pub fn check(self) -> Result<ValidClassificationEnsembleParams> {
        self.network.check()?;
        Ok(ValidClassificationEnsembleParams(self))
    }

    /// Checks the parameters, then fits: [`ClassificationEnsembleParams::check`] and
    /// [`ValidClassificationEnsembleParams::fit`].
    ///
    /// # Errors
    /// As those two.
    pub fn fit(&self, styles: &[StyleSequences]) -> Result<ClassificationEnsemble> {
        self.check()?.fit(styles)
    }
}

impl ValidClassificationEnsembleParams {
    /// Trains one ensemble per style on that style's sequences only.
    ///
    /// # Errors
    /// [`RbfError::SingleClass`] with fewer than two styles, [`RbfError::Empty`] for an empty label,
    /// [`RbfError::DuplicateLabel`],
    /// [`RbfError::EmptyClass`], [`RbfError::TooFewComponents`] (r < 2), [`RbfError::ShapeMismatch`] when
    /// sequences differ in shape, [`RbfError::NonFinite`], or a member's training error
    /// wrapped in [`RbfError::Member`] (the first in style and component order).
    pub fn fit(&self, styles: &[StyleSequences]) -> Result<ClassificationEnsemble> {
        let lambda = self.network.lambda();
        let mut one = self.fit_lambdas_checked(styles, &[lambda])?;
        one.pop().ok_or_else(|| RbfError::Empty {
            what: "lambdas".into(),
        })
    }

    /// One ensemble per ridge parameter of `lambdas`, each equal to the bit to what
    /// [`ValidClassificationEnsembleParams::fit`] trains with these parameters and that λ
    /// ([`ClassificationEnsembleParams::regularization`]), for less: the Gaussian designs and the OLS starting
    /// states are made once for all of them. For choosing λ by cross-validation.
    ///
    /// # Errors
    /// As [`ValidClassificationEnsembleParams::fit`], and [`RbfError::InvalidRegularization`] for a λ that is
    /// negative or not finite.
    pub fn fit_lambdas(
        &self,
        styles: &[StyleSequences],
        lambdas: &[f64],
    ) -> Result<Vec<ClassificationEnsemble>> {
        for &lambda in lambdas {
            self.network.regularization(lambda).check()?;
        }
        self.fit_lambdas_checked(styles, lambdas)
    }

    fn fit_lambdas_checked(
        &self,
        styles: &[StyleSequences],
        lambdas: &[f64],
    ) -> Result<Vec<ClassificationEnsemble>> {
        if styles.len() < 2 {
            return Err(RbfError::SingleClass {
                classes: styles.len(),
            });
        }
        for (k, s) in styles.iter().enumerate() {
            // As `validate` refuses for a model file: the model could not be read back.
            if s.label.is_empty() {
                return Err(RbfError::Empty {
                    what: format!("label {k}"),
                });
            }
            if styles.iter().take(k).any(|o| o.label == s.label) {
                return Err(RbfError::DuplicateLabel {
                    label: s.label.clone(),
                });
            }
            if s.sequences.is_empty() {
                return Err(RbfError::EmptyClass {
                    label: s.label.clone(),
                });
            }
        }
        let (frames, components) = styles
            .first()
            .and_then(|s| s.sequences.first())
            .map_or((0, 0), |s| s.dim());
        non_empty("sequence frames", frames)?;
        if components < 2 {
            return Err(RbfError::TooFewComponents { components });
        }
        for s in styles {
            for (n, seq) in s.sequences.iter().enumerate() {
                let what = |dim: &str| format!("style `{}`, sequence {n}: {dim}", s.label);
                check_len(&what("rows (frames)"), frames, seq.nrows())?;
                check_len(&what("columns (components)"), components, seq.ncols())?;
                check_finite(&what("values"), seq.view())?;
            }
        }
        // Per style: inputs Q × m (one C₁ per row), and the Gaussian design shared by its r − 1 networks.
        let inputs: Vec<Array2<f64>> = styles
            .iter()
            .map(|s| stack_column(&s.sequences, 0))
            .collect::<Result<_>>()?;
        let designs: Vec<Design> = inputs
            .par_iter()
            .map(|x| self.network.design(x.view()))
            .collect::<Result<_>>()?;
        let per_style = components - 1;
        // One job per (style, component C_{i+2}), in style and then component order.
        let jobs: Vec<(&StyleSequences, &Array2<f64>, &Design, usize)> = styles
            .iter()
            .zip(&inputs)
            .zip(&designs)
            .flat_map(|((s, x), d)| (0..per_style).map(move |i| (s, x, d, i)))
            .collect();
        let name = |_, &(s, _, _, i): &(&StyleSequences, _, _, usize)| {
            format!("style `{}`, component C{}", s.label, i + 2)
        };
        // Per job, one network per λ.
        let nets = train_all(&jobs, &name, &|&(s, x, design, i)| {
            let targets = stack_column(&s.sequences, i + 1)?;
            self.network
                .fit_lambdas_checked(x.view(), targets.view(), design, lambdas)
        })?;
        let mut per_lambda: Vec<Vec<RbfNetwork>> = lambdas
            .iter()
            .map(|_| Vec::with_capacity(nets.len()))
            .collect();
        for job in nets {
            for (out, net) in per_lambda.iter_mut().zip(job) {
                out.push(net);
            }
        }
        Ok(per_lambda
            .into_iter()
            .map(|nets| {
                let mut nets = nets.into_iter();
                let ensembles = (0..styles.len())
                    .map(|_| RbfEnsemble::from_members(nets.by_ref().take(per_style).collect()))
                    .collect();
                ClassificationEnsemble {
                    labels: styles.iter().map(|s| s.label.clone()).collect(),
                    frames,
                    components,
                    styles: ensembles,
                }
            })
            .collect())
    }
}
