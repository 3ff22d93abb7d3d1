//! Dot products between the rows of two matrices, `A·Bᵀ`, in register blocks of 4 × 8.
//!
//! The shared engine of DTW's local costs and COW's frame-point products. `A` is row-major with its rows padded
//! to a multiple of [`MR`]; `B` is given transposed (channel-major) with its columns padded to a multiple of
//! [`NR`], so each step is 4 broadcasts, one 8-wide load and 32 multiply-adds held in registers.

/// Rows of a block.
pub(crate) const MR: usize = 4;
/// Columns of a block.
pub(crate) const NR: usize = 8;

/// For every block whose top-left corner `(i0, j0)` `visit` accepts, computes the dot products of rows
/// `i0 .. i0 + 4` of `a` with columns `j0 .. j0 + 8` of `bt` and hands each valid one (`i < rows`, `j < cols`)
/// to `store(i, j, dot)`. With `FMA` the multiply-adds are fused: only for code compiled with the FMA feature,
/// since `mul_add` is a slow library call otherwise.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn blocked<const FMA: bool>(
    a: &[f64],
    bt: &[f64],
    ch: usize,
    rows: usize,
    cols: usize,
    cols_pad: usize,
    mut visit: impl FnMut(usize, usize) -> bool,
    mut store: impl FnMut(usize, usize, f64),
) {
    let mut i0 = 0;
    while i0 < rows {
        let mut j0 = 0;
        while j0 < cols {
            if !visit(i0, j0) {
                j0 += NR;
                continue;
            }
            let mut acc = [[0.0f64; NR]; MR];
            let ar = &a[i0 * ch..(i0 + MR) * ch];
            for c in 0..ch {
                let bj: &[f64; NR] = bt[c * cols_pad + j0..c * cols_pad + j0 + NR]
                    .try_into()
                    .unwrap_or(&[0.0; NR]);
                for (r, acc_r) in acc.iter_mut().enumerate() {
                    let x = ar[r * ch + c];
                    for l in 0..NR {
                        acc_r[l] = if FMA {
                            x.mul_add(bj[l], acc_r[l])
                        } else {
                            acc_r[l] + x * bj[l]
                        };
                    }
                }
            }
            for (r, acc_r) in acc.iter().enumerate().take(rows - i0) {
                for (l, &dot) in acc_r.iter().enumerate().take(cols - j0) {
                    store(i0 + r, j0 + l, dot);
                }
            }
            j0 += NR;
        }
        i0 += MR;
    }
}

/// Writes `x` (rows × ch, row-major) transposed into `out` as ch × `cols_pad` (zero padding).
pub(crate) fn transpose_padded(
    x: &[f64],
    rows: usize,
    ch: usize,
    cols_pad: usize,
    out: &mut Vec<f64>,
) {
    out.clear();
    out.resize(ch * cols_pad, 0.0);
    for i in 0..rows {
        for c in 0..ch {
            out[c * cols_pad + i] = x[i * ch + c];
        }
    }
}
