//! k-nearest-neighbour classification with the paper's four distances (§7, Table 3).

use ndarray::{Array2, ArrayView1, ArrayView2, Axis};
use rayon::prelude::*;

use crate::check;
use crate::error::{EvalError, Result};

/// How two samples (feature rows) are compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Distance {
    /// ‖u − v‖₂.
    Euclidean,
    /// Σ|u_i − v_i| (city-block, Manhattan, L1).
    CityBlock,
    /// 1 − u·v / (‖u‖ ‖v‖); undefined for a zero vector.
    Cosine,
    /// 1 − Pearson(u, v), i.e. the cosine distance of the mean-centred rows; undefined for a constant row.
    Correlation,
}

impl Distance {
    /// The four distances in the order of the paper's table.
    pub const ALL: [Distance; 4] = [
        Distance::Euclidean,
        Distance::CityBlock,
        Distance::Cosine,
        Distance::Correlation,
    ];

    /// A short lowercase name: `euclidean`, `cityblock`, `cosine`, `correlation` (MATLAB's and SciPy's names).
    pub fn name(self) -> &'static str {
        match self {
            Distance::Euclidean => "euclidean",
            Distance::CityBlock => "cityblock",
            Distance::Cosine => "cosine",
            Distance::Correlation => "correlation",
        }
    }

    /// Rows as they are compared: unchanged for the Minkowski distances, scaled to unit norm (after centring,
    /// for correlation) for the angular ones, so that a distance is then one dot product.
    fn prepare(self, x: ArrayView2<'_, f64>, what: &'static str) -> Result<Array2<f64>> {
        let mut out = x.as_standard_layout().into_owned();
        if matches!(self, Distance::Euclidean | Distance::CityBlock) {
            return Ok(out);
        }
        for (row, mut r) in out.axis_iter_mut(Axis(0)).enumerate() {
            if self == Distance::Correlation {
                let mean = r.sum() / r.len() as f64;
                r.mapv_inplace(|v| v - mean);
            }
            let norm = r.dot(&r).sqrt();
            if !norm.is_finite() {
                // Dividing by an infinite norm would make the row 0 and every distance to it 1.
                return Err(EvalError::Overflow {
                    what: match what {
                        "query features" => "norm of query features",
                        _ => "norm of training features",
                    },
                    row,
                    value: norm,
                });
            }
            // A centred row of identical values is exactly zero only if the mean is exact; allow for its rounding.
            let scale = x.row(row).iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let floor = match self {
                Distance::Correlation => 1e-12 * scale * (r.len() as f64).sqrt(),
                _ => 0.0,
            };
            if norm <= floor {
                return Err(match self {
                    Distance::Correlation => EvalError::ConstantRow { what, row },
                    _ => EvalError::ZeroNorm { what, row },
                });
            }
            r.mapv_inplace(|v| v / norm);
        }
        Ok(out)
    }

    /// The distance between two prepared rows, for the Minkowski distances (the angular ones go through one
    /// matrix product in [`Knn::distances`]).
    fn minkowski(self, a: ArrayView1<'_, f64>, b: ArrayView1<'_, f64>) -> f64 {
        match self {
            Distance::Euclidean => sum_pairs(a, b, |x, y| (x - y) * (x - y)).sqrt(),
            _ => sum_pairs(a, b, |x, y| (x - y).abs()),
        }
    }
}

/// Σ f(a_i, b_i) with eight running sums, so that the compiler can vectorise it (one sequential sum cannot
/// be reordered); rows of long flattened cycles make this the cost of k-NN.
fn sum_pairs(a: ArrayView1<'_, f64>, b: ArrayView1<'_, f64>, f: impl Fn(f64, f64) -> f64) -> f64 {
    let (Some(a), Some(b)) = (a.as_slice(), b.as_slice()) else {
        return a.iter().zip(b).map(|(&x, &y)| f(x, y)).sum();
    };
    let (ca, ra) = a.as_chunks::<8>();
    let (cb, rb) = b.as_chunks::<8>();
    let mut acc = [0.0; 8];
    for (x, y) in ca.iter().zip(cb) {
        for ((acc, &x), &y) in acc.iter_mut().zip(x).zip(y) {
            *acc += f(x, y);
        }
    }
    acc.iter().sum::<f64>() + ra.iter().zip(rb).map(|(&x, &y)| f(x, y)).sum::<f64>()
}

/// Parameters of a [`Knn`] classifier; build with [`Knn::params`], check with [`KnnParams::check`], fit
/// with [`ValidKnnParams::fit`] (or both at once with [`KnnParams::fit`]).
#[derive(Debug, Clone, PartialEq)]
pub struct KnnParams {
    distance: Distance,
    k: usize,
}

checked_params! {
    /// [`KnnParams`] that [`KnnParams::check`] accepted: fits a [`Knn`] with [`ValidKnnParams::fit`].
    ValidKnnParams(KnnParams)
}

/// A fitted k-nearest-neighbour classifier: the prepared training rows and their labels.
///
/// Prediction sorts the training samples by (distance, training index), so that equal distances go to the
/// smaller index, and takes the majority label of the first k; a tie between labels goes to the label whose
/// first member comes first in that order (for k = 1 this is simply the nearest sample).
#[derive(Debug, Clone)]
pub struct Knn {
    distance: Distance,
    k: usize,
    train: Array2<f64>,
    labels: Vec<usize>,
    classes: Vec<usize>,
}

impl Knn {
    /// Parameters for a k-NN classifier with the given distance; k defaults to 1 (the paper's 1-NN).
    pub fn params(distance: Distance) -> KnnParams {
        KnnParams { distance, k: 1 }
    }

    /// The distance used.
    pub fn distance(&self) -> Distance {
        self.distance
    }

    /// The number of neighbours that vote.
    pub fn k(&self) -> usize {
        self.k
    }

    /// The distinct training labels, ascending.
    pub fn classes(&self) -> &[usize] {
        &self.classes
    }

    /// Distances from each query row to each training row: an `n_query × n_train` matrix.
    ///
    /// `x` is `n_query × n_features`, rows are samples.
    ///
    /// # Errors
    /// [`EvalError::Empty`], [`EvalError::ShapeMismatch`] (wrong number of columns), [`EvalError::NonFinite`];
    /// [`EvalError::ZeroNorm`] / [`EvalError::ConstantRow`] naming the query row under the cosine / correlation
    /// distance; [`EvalError::Overflow`] when a row's norm or a distance overflows (features near `f64::MAX`).
    pub fn distances(&self, x: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        let q = self.prepare_query(x)?;
        if matches!(self.distance, Distance::Cosine | Distance::Correlation) {
            return Ok(q.dot(&self.train.t()).mapv(|c| 1.0 - c));
        }
        let rows: Vec<Vec<f64>> = (0..q.nrows())
            .into_par_iter()
            .map(|r| {
                let qr = q.row(r);
                self.train
                    .rows()
                    .into_iter()
                    .map(|tr| self.distance.minkowski(qr, tr))
                    .collect()
            })
            .collect();
        let mut out = Array2::zeros((q.nrows(), self.train.nrows()));
        for (row, (mut to, from)) in out.rows_mut().into_iter().zip(rows).enumerate() {
            // Finite features can still overflow (squares or sums beyond f64::MAX); every training sample
            // at distance ∞ would tie, and the vote would name the first one's class.
            if let Some(&value) = from.iter().find(|d| !d.is_finite()) {
                return Err(EvalError::Overflow {
                    what: "k-NN distances",
                    row,
                    value,
                });
            }
            to.iter_mut().zip(from).for_each(|(t, d)| *t = d);
        }
        Ok(out)
    }

    /// The predicted label of each query row (`n_query × n_features`).
    ///
    /// # Errors
    /// As [`Knn::distances`].
    pub fn predict(&self, x: ArrayView2<'_, f64>) -> Result<Vec<usize>> {
        let d = self.distances(x)?;
        d.rows().into_iter().map(|row| self.vote(row)).collect()
    }

    fn prepare_query(&self, x: ArrayView2<'_, f64>) -> Result<Array2<f64>> {
        check::query_matrix(x, self.train.ncols())?;
        self.distance.prepare(x, "query features")
    }

    /// The majority label among the k nearest in one row of [`Knn::distances`].
    ///
    /// Distances are finite here ([`Knn::distances`] refuses others), so `total_cmp` orders them as `<` does.
    fn vote(&self, distances: ArrayView1<'_, f64>) -> Result<usize> {
        let mut order: Vec<(f64, usize)> = distances.iter().copied().zip(0..).collect();
        let by_distance =
            |a: &(f64, usize), b: &(f64, usize)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        if self.k < order.len() {
            order.select_nth_unstable_by(self.k - 1, by_distance);
            order.truncate(self.k);
        }
        order.sort_unstable_by(by_distance);
        // Counts in order of first appearance; keeping the first maximum breaks ties by nearness.
        let mut counts: Vec<(usize, usize)> = Vec::with_capacity(self.k);
        for label in order
            .iter()
            .filter_map(|&(_, i)| self.labels.get(i).copied())
        {
            match counts.iter_mut().find(|(l, _)| *l == label) {
                Some((_, c)) => *c += 1,
                None => counts.push((label, 1)),
            }
        }
        counts
            .into_iter()
            .reduce(|best, c| if c.1 > best.1 { c } else { best })
            .map(|(label, _)| label)
            .ok_or(EvalError::Empty {
                what: "k-NN neighbours",
            })
    }
}

impl KnnParams {
    /// Sets the number of neighbours that vote. Default: 1.
    pub fn k(mut self, k: usize) -> Self {
        self.k = k;
        self
    }

    /// Checks the parameters on their own (k ≥ 1); [`ValidKnnParams::fit`] also checks k ≤ n_train.
    ///
    /// # Errors
    /// [`EvalError::InvalidParameter`] for k = 0.
    pub fn check(self) -> Result<ValidKnnParams> {
        if self.k == 0 {
            return Err(EvalError::InvalidParameter {
                name: "k",
                expected: "at least 1",
                value: 0.0,
            });
        }
        Ok(ValidKnnParams(self))
    }

    /// Checks the parameters, then fits: [`KnnParams::check`] and [`ValidKnnParams::fit`].
    ///
    /// # Errors
    /// As those two.
    pub fn fit(&self, x: ArrayView2<'_, f64>, labels: &[usize]) -> Result<Knn> {
        self.clone().check()?.fit(x, labels)
    }
}

impl ValidKnnParams {
    /// Stores the training set: `x` is `n_train × n_features` (rows are samples), `labels[i]` is row i's class.
    ///
    /// # Errors
    /// [`EvalError::Empty`], [`EvalError::NonFinite`], [`EvalError::ShapeMismatch`] (one label per row),
    /// [`EvalError::SingleClass`], [`EvalError::InvalidK`]
    /// (k > n_train), and [`EvalError::ZeroNorm`] /
    /// [`EvalError::ConstantRow`] naming the training row under the cosine / correlation distance;
    /// [`EvalError::Overflow`] when a training row's norm overflows under the cosine / correlation distance.
    pub fn fit(&self, x: ArrayView2<'_, f64>, labels: &[usize]) -> Result<Knn> {
        let classes = check::training_set(x, labels, "k-NN training")?;
        if self.k > x.nrows() {
            return Err(EvalError::InvalidK {
                k: self.k,
                n_train: x.nrows(),
            });
        }
        Ok(Knn {
            distance: self.distance,
            k: self.k,
            train: self.distance.prepare(x, "training features")?,
            labels: labels.to_vec(),
            classes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn nearest_sample_wins_and_ties_go_to_the_smaller_index() {
        let x = array![[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]];
        let knn = Knn::params(Distance::Euclidean)
            .fit(x.view(), &[5, 7, 9])
            .unwrap();
        // (1, 1) is √2 from all three; index 0 wins.
        let p = knn.predict(array![[1.0, 1.0], [1.9, 0.1]].view()).unwrap();
        assert_eq!(p, vec![5, 7]);
    }

    #[test]
    fn label_tie_goes_to_the_nearer_member() {
        let x = array![[0.0], [1.0], [3.0], [10.0]];
        let knn = Knn::params(Distance::CityBlock)
            .k(2)
            .fit(x.view(), &[0, 0, 1, 1])
            .unwrap();
        // Neighbours of 2.1: 3.0 (class 1, d 0.9) then 1.0 (class 0, d 1.1): one vote each, class 1 is nearer.
        assert_eq!(knn.predict(array![[2.1]].view()).unwrap(), vec![1]);
    }

    #[test]
    fn angular_distances_reject_degenerate_rows() {
        let x = array![[1.0, 2.0], [0.0, 0.0]];
        let err = Knn::params(Distance::Cosine)
            .fit(x.view(), &[0, 1])
            .unwrap_err();
        assert_eq!(
            err,
            EvalError::ZeroNorm {
                what: "training features",
                row: 1
            }
        );
        let x = array![[1.0, 2.0], [3.0, 3.0]];
        let err = Knn::params(Distance::Correlation)
            .fit(x.view(), &[0, 1])
            .unwrap_err();
        assert_eq!(
            err,
            EvalError::ConstantRow {
                what: "training features",
                row: 1
            }
        );
        let knn = Knn::params(Distance::Correlation)
            .fit(array![[1.0, 2.0, 4.0], [3.0, 2.0, 1.0]].view(), &[0, 1])
            .unwrap();
        let err = knn
            .predict(array![[1.0, 2.0, 3.0], [0.1, 0.1, 0.1]].view())
            .unwrap_err();
        assert_eq!(
            err,
            EvalError::ConstantRow {
                what: "query features",
                row: 1
            }
        );
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let x = array![[1.0], [f64::NAN]];
        assert!(matches!(
            Knn::params(Distance::Euclidean).fit(x.view(), &[0, 1]),
            Err(EvalError::NonFinite { row: 1, col: 0, .. })
        ));
        let x = array![[1.0], [2.0]];
        assert!(matches!(
            Knn::params(Distance::Euclidean).fit(x.view(), &[0, 0]),
            Err(EvalError::SingleClass { classes: 1, .. })
        ));
        assert!(matches!(
            Knn::params(Distance::Euclidean).k(3).fit(x.view(), &[0, 1]),
            Err(EvalError::InvalidK { k: 3, n_train: 2 })
        ));
        let knn = Knn::params(Distance::Euclidean)
            .fit(x.view(), &[0, 1])
            .unwrap();
        assert!(matches!(
            knn.predict(array![[1.0, 2.0]].view()),
            Err(EvalError::ShapeMismatch {
                expected: 1,
                got: 2,
                ..
            })
        ));
        assert!(matches!(
            knn.predict(Array2::zeros((0, 1)).view()),
            Err(EvalError::Empty { .. })
        ));
    }
}
