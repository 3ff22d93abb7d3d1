//! Confusion matrices, per-class accuracy and their mean, as the paper's Table 3 reports them.

use ndarray::{Array2, ArrayView2};

use crate::check::sorted_unique;
use crate::error::{EvalError, Result};

/// Counts of (true class, predicted class) over a fixed, ascending list of classes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Confusion {
    classes: Vec<usize>,
    counts: Array2<usize>,
}

impl Confusion {
    /// An empty table over `classes` (deduplicated and sorted).
    pub fn new(classes: &[usize]) -> Confusion {
        let classes = sorted_unique(classes);
        let n = classes.len();
        Confusion {
            classes,
            counts: Array2::zeros((n, n)),
        }
    }

    /// The table of paired `truth` and `predicted` labels, over the classes that occur in either.
    ///
    /// # Errors
    /// [`EvalError::Empty`] for no labels, [`EvalError::ShapeMismatch`] for lists of different lengths.
    pub fn from_labels(truth: &[usize], predicted: &[usize]) -> Result<Confusion> {
        if truth.is_empty() {
            return Err(EvalError::Empty {
                what: "true labels",
            });
        }
        if predicted.len() != truth.len() {
            return Err(EvalError::ShapeMismatch {
                what: "predicted labels (one per true label)",
                expected: truth.len(),
                got: predicted.len(),
            });
        }
        let all: Vec<usize> = truth.iter().chain(predicted).copied().collect();
        let mut table = Confusion::new(&all);
        for (&t, &p) in truth.iter().zip(predicted) {
            table.add(t, p)?;
        }
        Ok(table)
    }

    /// Counts one prediction.
    ///
    /// # Errors
    /// [`EvalError::UnknownLabel`] when either label is not one of the table's classes.
    pub fn add(&mut self, truth: usize, predicted: usize) -> Result<()> {
        let t = self.position(truth)?;
        let p = self.position(predicted)?;
        // Both positions index `classes`, and the table is classes × classes.
        if let Some(count) = self.counts.get_mut([t, p]) {
            *count += 1;
        }
        Ok(())
    }

    /// The classes, ascending; row and column order of [`Confusion::counts`].
    pub fn classes(&self) -> &[usize] {
        &self.classes
    }

    /// The counts: `n_classes × n_classes`, rows the true class, columns the predicted one.
    pub fn counts(&self) -> ArrayView2<'_, usize> {
        self.counts.view()
    }

    /// The fraction of each class's samples predicted as that class (its recall), for the classes that have
    /// samples, in class order.
    pub fn per_class(&self) -> Vec<(usize, f64)> {
        self.classes
            .iter()
            .zip(self.counts.rows())
            .zip(self.counts.diag())
            .filter_map(|((&class, row), &correct)| {
                let total: usize = row.sum();
                (total > 0).then(|| (class, correct as f64 / total as f64))
            })
            .collect()
    }

    /// The mean of the per-class accuracies (the paper's "average"; insensitive to class sizes), `None` when no
    /// prediction was counted.
    pub fn average(&self) -> Option<f64> {
        let per = self.per_class();
        (!per.is_empty()).then(|| per.iter().map(|p| p.1).sum::<f64>() / per.len() as f64)
    }

    /// Correct predictions over all predictions, `None` when none was counted.
    pub fn overall(&self) -> Option<f64> {
        let total: usize = self.counts.sum();
        let correct: usize = self.counts.diag().sum();
        (total > 0).then(|| correct as f64 / total as f64)
    }

    fn position(&self, label: usize) -> Result<usize> {
        self.classes
            .binary_search(&label)
            .map_err(|_| EvalError::UnknownLabel {
                label,
                classes: self.classes.clone(),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn average_is_the_mean_of_per_class_accuracies() {
        // Class 0: 3 of 4 right; class 1: 1 of 1 right. Average 0.875, overall 0.8.
        let c = Confusion::from_labels(&[0, 0, 0, 0, 1], &[0, 0, 0, 1, 1]).unwrap();
        assert_eq!(c.per_class(), vec![(0, 0.75), (1, 1.0)]);
        assert_eq!(c.average(), Some(0.875));
        assert_eq!(c.overall(), Some(0.8));
        assert_eq!(c.counts()[[0, 1]], 1);
        let mut e = Confusion::new(&[3, 1]);
        assert_eq!(e.average(), None);
        assert!(matches!(
            e.add(2, 1),
            Err(EvalError::UnknownLabel { label: 2, .. })
        ));
    }
}
