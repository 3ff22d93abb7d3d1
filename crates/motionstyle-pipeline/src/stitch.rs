//! Putting translated cycles back together into a take (METHOD §6): seams blended so the motion stays continuous.

use motionstyle_mocap::signal::smoothstep;
use ndarray::{Array2, ArrayView1, ArrayViewMut2, s};

/// Concatenates frame blocks (each frames × channels, all with the same channel count) and removes the jumps at
/// their seams.
///
/// Cycles translated one by one start and end in similar but not identical postures, so at a seam the last frame
/// of one block and the first of the next can differ. The jump `J` (the first frame of the next block minus the
/// linear extrapolation of the previous block) is spread over `blend` frames on each side with a smooth ramp:
/// half of it added to the end of the earlier block, half subtracted from the start of the later one. With
/// `blend = 0` the blocks are only concatenated.
///
/// # Panics
/// If the blocks have different channel counts.
pub fn concat_blended(blocks: &[Array2<f64>], blend: usize) -> Array2<f64> {
    let total: usize = blocks.iter().map(|b| b.nrows()).sum();
    let ncols = blocks.first().map_or(0, |b| b.ncols());
    let mut out = Array2::zeros((total, ncols));
    let mut at = 0;
    let mut seams = Vec::new();
    for b in blocks {
        assert_eq!(b.ncols(), ncols, "blocks must have the same channels");
        out.slice_mut(s![at..at + b.nrows(), ..]).assign(b);
        if at > 0 && b.nrows() > 0 {
            seams.push(at);
        }
        at += b.nrows();
    }
    let mut prev_seam = 0;
    let mut jump = Vec::with_capacity(ncols);
    for (k, &seam) in seams.iter().enumerate() {
        let next_seam = seams.get(k + 1).copied().unwrap_or(total);
        let (earlier, later) =
            out.multi_slice_mut((s![prev_seam..seam, ..], s![seam..next_seam, ..]));
        blend_seam(earlier, later, blend, &mut jump);
        prev_seam = seam;
    }
    out
}

/// Removes the jump at the seam between two adjacent blocks, in place (the rule of [`concat_blended`]): the jump
/// `J` (the first row of `later` minus the linear extrapolation of `earlier`) is spread with smooth ramps over up
/// to `blend` rows on each side, never more than half of either block, half of it added to the end of `earlier`,
/// half subtracted from the start of `later`. Also the seam of a stream's pieces, blended as they arrive. `jump`
/// is a buffer for the jump.
pub(crate) fn blend_seam(
    mut earlier: ArrayViewMut2<'_, f64>,
    mut later: ArrayViewMut2<'_, f64>,
    blend: usize,
    jump: &mut Vec<f64>,
) {
    let (np, nn) = (earlier.nrows(), later.nrows());
    // Never ramp further than half of either neighbouring block, so ramps of two seams do not overlap.
    let before = blend.min(np / 2);
    let after = blend.min(nn / 2);
    if before == 0 || after == 0 {
        return;
    }
    seam_jump(earlier.view(), later.view(), jump);
    let jump = ArrayView1::from(jump.as_slice());
    for i in 0..before {
        // Weight rises from ~0 to 1/2 at the seam.
        let w = 0.5 * smoothstep((i + 1) as f64 / (before + 1) as f64);
        earlier.row_mut(np - before + i).scaled_add(w, &jump);
    }
    for i in 0..after {
        let w = 0.5 * smoothstep(1.0 - i as f64 / (after + 1) as f64);
        later.row_mut(i).scaled_add(-w, &jump);
    }
}

/// Removes the jump at a seam whose earlier side is already fixed (a stream's frames already released): the jump
/// `J` of [`blend_seam`] (the first row of `later` minus the linear extrapolation of the last two rows of
/// `earlier`) is taken up by `later` alone, all of it at its first row and none after `frames` rows (never more
/// than half of `later`). Rows before the last two of `earlier` are not read. `jump` is a buffer for the jump.
pub(crate) fn blend_after(
    earlier: ndarray::ArrayView2<'_, f64>,
    mut later: ArrayViewMut2<'_, f64>,
    frames: usize,
    jump: &mut Vec<f64>,
) {
    let (np, nn) = (earlier.nrows(), later.nrows());
    let after = frames.min(nn / 2);
    if np < 2 || after == 0 {
        return;
    }
    seam_jump(earlier, later.view(), jump);
    let jump = ArrayView1::from(jump.as_slice());
    for i in 0..after {
        let w = smoothstep(1.0 - i as f64 / after as f64);
        later.row_mut(i).scaled_add(-w, &jump);
    }
}

/// The jump at a seam, into `jump` (one value per column): the first row of `later` minus the linear
/// extrapolation of the last two rows of `earlier` (at least two rows each side of the caller's check).
fn seam_jump(
    earlier: ndarray::ArrayView2<'_, f64>,
    later: ndarray::ArrayView2<'_, f64>,
    jump: &mut Vec<f64>,
) {
    let np = earlier.nrows();
    let (last, before, first) = (earlier.row(np - 1), earlier.row(np - 2), later.row(0));
    jump.clear();
    jump.extend(
        first
            .iter()
            .zip(last.iter().zip(&before))
            .map(|(f, (l, b))| f - (l + (l - b))),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn continuous_blocks_are_left_alone() {
        // A straight line cut in two: the extrapolation predicts the next frame exactly, so nothing moves.
        let a = array![[0.0], [1.0], [2.0], [3.0]];
        let b = array![[4.0], [5.0], [6.0], [7.0]];
        let out = concat_blended(&[a, b], 2);
        for (i, v) in out.column(0).iter().enumerate() {
            assert!((v - i as f64).abs() < 1e-12);
        }
    }

    #[test]
    fn a_jump_is_shrunk_and_spread() {
        let a = Array2::from_elem((6, 1), 0.0);
        let b = Array2::from_elem((6, 1), 10.0);
        let out = concat_blended(&[a, b], 3);
        assert_eq!(out.nrows(), 12);
        let biggest = out
            .column(0)
            .windows(2)
            .into_iter()
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max);
        assert!(biggest < 10.0 * 0.6, "largest step {biggest}");
        // Far from the seam the blocks keep their values.
        assert_eq!(out[[0, 0]], 0.0);
        assert_eq!(out[[11, 0]], 10.0);
    }
}
