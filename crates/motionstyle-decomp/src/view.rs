//! Zero-copy bridges between ndarray views and faer matrix views.
//!
//! ndarray and faer describe a strided matrix the same way (a pointer to element (0, 0) plus a signed element
//! stride per axis), so a view of one is a view of the other without copying. These two functions hold the
//! crate's only `unsafe` code.

use faer::{MatMut, MatRef};
use ndarray::{ArrayView2, ArrayViewMut2, Axis};

/// A faer view of the same memory as `a`, with `a`'s strides (row-major, column-major, transposed, sliced with
/// a step or reversed: all work).
pub(crate) fn faer_ref(a: ArrayView2<'_, f64>) -> MatRef<'_, f64> {
    let (rows, cols) = a.dim();
    let (rs, cs) = (a.stride_of(Axis(0)), a.stride_of(Axis(1)));
    // SAFETY: ndarray guarantees that `as_ptr() + i·rs + j·cs` is a valid, initialised f64 for every i < rows,
    // j < cols, for the view's lifetime, which the returned MatRef borrows; faer reads exactly those elements
    // (and none at all when a dimension is 0, where ndarray's pointer is dangling but non-null, as faer needs).
    unsafe { MatRef::from_raw_parts(a.as_ptr(), rows, cols, rs, cs) }
}

/// A mutable faer view of the same memory as `a`.
pub(crate) fn faer_mut(mut a: ArrayViewMut2<'_, f64>) -> MatMut<'_, f64> {
    let (rows, cols) = a.dim();
    let (rs, cs) = (a.stride_of(Axis(0)), a.stride_of(Axis(1)));
    // SAFETY: as in `faer_ref`; in addition a mutable ndarray view has exclusive access and never maps two
    // indices to one element (ndarray refuses overlapping strides for mutable views), which is what faer's
    // MatMut requires.
    unsafe { MatMut::from_raw_parts_mut(a.as_mut_ptr(), rows, cols, rs, cs) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::matmul::matmul;
    use faer::{Accum, Par};
    use ndarray::{Array2, ShapeBuilder, s};

    fn grid(rows: usize, cols: usize) -> Array2<f64> {
        Array2::from_shape_fn((rows, cols), |(i, j)| (i * 100 + j) as f64 + 0.25)
    }

    fn assert_same(a: ArrayView2<'_, f64>, m: MatRef<'_, f64>) {
        assert_eq!((m.nrows(), m.ncols()), a.dim());
        for ((i, j), &v) in a.indexed_iter() {
            assert_eq!(m[(i, j)], v, "element ({i}, {j})");
        }
    }

    #[test]
    fn views_of_every_layout_read_the_same_elements() {
        let a = grid(7, 5);
        let f = Array2::from_shape_vec((7, 5).f(), a.t().iter().copied().collect()).unwrap();
        assert_eq!(a, f);
        assert_same(a.view(), faer_ref(a.view()));
        assert_same(f.view(), faer_ref(f.view()));
        assert_same(a.t(), faer_ref(a.t()));
        let stepped = a.slice(s![1..;2, ..;3]);
        assert_same(stepped, faer_ref(stepped));
        let reversed = a.slice(s![..;-1, 1..4;-1]);
        assert_same(reversed, faer_ref(reversed));
        let empty = a.slice(s![3..3, ..]);
        assert_same(empty, faer_ref(empty));
    }

    #[test]
    fn product_through_views_matches_ndarray_dot() {
        let a = grid(6, 4);
        let b = grid(9, 6);
        // lhs transposed and reversed, rhs a strided slice, output a column slice of a larger array
        let lhs = a.slice(s![..;-1, ..]);
        let rhs = b.slice(s![..;2, ..]).reversed_axes();
        let expected = lhs.t().dot(&rhs);
        let mut big = Array2::<f64>::zeros((4, 11));
        {
            let out = big.slice_mut(s![.., 1..;2]);
            matmul(
                faer_mut(out),
                Accum::Replace,
                faer_ref(lhs.t()),
                faer_ref(rhs),
                1.0,
                Par::Seq,
            );
        }
        assert_eq!(big.slice(s![.., 1..;2]), expected);
        assert!(
            big.slice(s![.., ..;2]).iter().all(|&v| v == 0.0),
            "untouched columns stay zero"
        );
    }
}
