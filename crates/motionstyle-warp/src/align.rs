//! Warping a whole data set onto one reference (paper §5.1, METHOD §2), with any [`Warper`].

use ndarray::{Array2, ArrayView2};

use crate::error::{Result, WarpError, check_matrix};
use crate::map::Warp;
use crate::reference::{ReferenceSelection, select_reference};

/// A warping algorithm: finds the warp that maps a sample onto a target's time base. COW, DTW, plain linear
/// resampling and a user's own algorithm implement it, so the pipeline and the benches take any of them.
///
/// Both matrices are rows = frames, columns = channels, with the same channel count; one warp serves all the
/// channels of the sample (and any other channel of the same sequence, see [`Warp::apply`]).
pub trait Warper {
    /// The warp of `sample` onto `target`: its output has `target.nrows()` frames.
    ///
    /// # Errors
    /// Whatever the algorithm cannot take; errors for which [`WarpError::is_length_limit`] holds make
    /// [`align`] fall back to linear resampling.
    fn warp(&mut self, target: ArrayView2<'_, f64>, sample: ArrayView2<'_, f64>) -> Result<Warp>;

    /// [`Warper::warp`] into `out`, for a loop over many sequences: [`Cow`](crate::Cow) and [`Linear`] reuse
    /// `out`'s knot buffers and allocate nothing once the largest pair has been seen; the default replaces `out`
    /// by [`Warper::warp`]'s result. On error `out` is a valid warp but not the pair's.
    ///
    /// # Errors
    /// As [`Warper::warp`].
    fn warp_into(
        &mut self,
        target: ArrayView2<'_, f64>,
        sample: ArrayView2<'_, f64>,
        out: &mut Warp,
    ) -> Result<()> {
        *out = self.warp(target, sample)?;
        Ok(())
    }
}

impl<W: Warper + ?Sized> Warper for &mut W {
    fn warp(&mut self, target: ArrayView2<'_, f64>, sample: ArrayView2<'_, f64>) -> Result<Warp> {
        (**self).warp(target, sample)
    }

    fn warp_into(
        &mut self,
        target: ArrayView2<'_, f64>,
        sample: ArrayView2<'_, f64>,
        out: &mut Warp,
    ) -> Result<()> {
        (**self).warp_into(target, sample, out)
    }
}

impl<W: Warper + ?Sized> Warper for Box<W> {
    fn warp(&mut self, target: ArrayView2<'_, f64>, sample: ArrayView2<'_, f64>) -> Result<Warp> {
        (**self).warp(target, sample)
    }

    fn warp_into(
        &mut self,
        target: ArrayView2<'_, f64>,
        sample: ArrayView2<'_, f64>,
        out: &mut Warp,
    ) -> Result<()> {
        (**self).warp_into(target, sample, out)
    }
}

/// Plain linear resampling to the target's length: the baseline COW and DTW are compared against.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Linear;

impl Warper for Linear {
    fn warp(&mut self, target: ArrayView2<'_, f64>, sample: ArrayView2<'_, f64>) -> Result<Warp> {
        check_matrix("target", target, 2)?;
        check_matrix("sample", sample, 2)?;
        Ok(Warp::linear(target.nrows(), sample.nrows()))
    }

    fn warp_into(
        &mut self,
        target: ArrayView2<'_, f64>,
        sample: ArrayView2<'_, f64>,
        out: &mut Warp,
    ) -> Result<()> {
        check_matrix("target", target, 2)?;
        check_matrix("sample", sample, 2)?;
        // The knots of `Warp::linear` (both lengths are at least 2 here).
        let (t, s) = ((target.nrows() - 1) as f64, (sample.nrows() - 1) as f64);
        out.set_knots(&[0.0, t], &[0.0, s])
    }
}

/// A data set warped onto one reference.
#[derive(Debug, Clone, PartialEq)]
pub struct AlignedSet {
    /// Index of the reference sequence (for [`align`]; `None` when the reference was given, see [`align_to`]).
    pub reference: Option<usize>,
    /// The reference selection, when [`align`] made it.
    pub selection: Option<ReferenceSelection>,
    /// One warp per sequence, in input order (the identity for the reference itself).
    pub warps: Vec<Warp>,
    /// The warped sequences, each with the reference's number of frames.
    pub warped: Vec<Array2<f64>>,
    /// Sequences the warper could not take (lengths outside its limits), linearly resampled instead.
    pub resampled: Vec<usize>,
}

/// Chooses the reference by global similarity ([`select_reference`]) and warps every sequence onto it with one
/// path shared by all its channels.
///
/// # Errors
/// As [`select_reference`]; any error of the warper other than a length limit.
pub fn align<W: Warper + ?Sized>(
    sequences: &[ArrayView2<'_, f64>],
    warper: &mut W,
) -> Result<AlignedSet> {
    let selection = select_reference(sequences)?;
    let r = selection.index;
    let mut set = warp_all(sequences[r], sequences, Some(r), warper)?;
    set.reference = Some(r);
    set.selection = Some(selection);
    Ok(set)
}

/// Warps every sequence onto a given reference (e.g. one chosen on the training fold of a cross-validation).
///
/// # Errors
/// [`WarpError::NoSequences`] for an empty set; bad reference data; any error of the warper other than a length
/// limit.
pub fn align_to<W: Warper + ?Sized>(
    reference: ArrayView2<'_, f64>,
    sequences: &[ArrayView2<'_, f64>],
    warper: &mut W,
) -> Result<AlignedSet> {
    if sequences.is_empty() {
        return Err(WarpError::NoSequences);
    }
    check_matrix("reference", reference, 2)?;
    warp_all(reference, sequences, None, warper)
}

fn warp_all<W: Warper + ?Sized>(
    reference: ArrayView2<'_, f64>,
    sequences: &[ArrayView2<'_, f64>],
    skip: Option<usize>,
    warper: &mut W,
) -> Result<AlignedSet> {
    let mut warps = Vec::with_capacity(sequences.len());
    let mut warped = Vec::with_capacity(sequences.len());
    let mut resampled = Vec::new();
    for (k, s) in sequences.iter().enumerate() {
        let warp = if Some(k) == skip {
            Warp::identity(s.nrows())
        } else {
            match warper.warp(reference, *s) {
                Ok(w) => w,
                Err(e) if e.is_length_limit() => {
                    check_matrix(&format!("sequence {k}"), *s, 2)?;
                    resampled.push(k);
                    Warp::linear(reference.nrows(), s.nrows())
                }
                Err(e) => return Err(e),
            }
        };
        warped.push(warp.apply(*s)?);
        warps.push(warp);
    }
    Ok(AlignedSet {
        reference: None,
        selection: None,
        warps,
        warped,
        resampled,
    })
}
