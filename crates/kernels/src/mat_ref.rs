//! [`MatRef`]: the strided, read-only matrix view every product here takes, and the row and
//! column copies the kernels pack panels with.

/// A read-only strided view of a `rows × cols` matrix inside a slice: element `(i, j)` is
/// `data[i · row_stride + j · col_stride]`.
#[derive(Clone, Copy, Debug)]
pub struct MatRef<'a> {
    pub(crate) data: &'a [f32],
    pub(crate) rows: usize,
    pub(crate) cols: usize,
    pub(crate) row_stride: usize,
    pub(crate) col_stride: usize,
}

impl<'a> MatRef<'a> {
    /// A row-major `rows × cols` matrix at the start of `data`.
    pub fn row_major(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self::strided(data, rows, cols, cols, 1)
    }

    /// The transpose of the row-major `cols × rows` matrix at the start of `data`, viewed as
    /// `rows × cols` without copying.
    pub fn transposed(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self::strided(data, rows, cols, 1, rows)
    }

    /// A view with explicit strides.
    ///
    /// # Panics
    /// If the last element lies beyond `data`.
    pub fn strided(
        data: &'a [f32],
        rows: usize,
        cols: usize,
        row_stride: usize,
        col_stride: usize,
    ) -> Self {
        if rows > 0 && cols > 0 {
            let last = (rows - 1) * row_stride + (cols - 1) * col_stride;
            assert!(
                last < data.len(),
                "a {rows}×{cols} matrix with strides ({row_stride}, {col_stride}) needs {} \
                 elements, the slice has {}",
                last + 1,
                data.len()
            );
        }
        MatRef {
            data,
            rows,
            cols,
            row_stride,
            col_stride,
        }
    }
}

impl MatRef<'_> {
    /// The number of rows.
    #[inline]
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The number of columns.
    #[inline]
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Element `(i, j)`.
    ///
    /// # Panics
    /// If it lies outside the matrix.
    #[inline]
    pub fn at(&self, i: usize, j: usize) -> f32 {
        assert!(
            i < self.rows && j < self.cols,
            "({i}, {j}) outside {}×{}",
            self.rows,
            self.cols
        );
        self.data[i * self.row_stride + j * self.col_stride]
    }

    /// Copies `(i, j0 .. j0 + out.len())` into `out`: one slice copy when the row is
    /// contiguous (packing's fast path), a strided read otherwise.
    ///
    /// # Panics
    /// If the segment lies outside the matrix.
    #[inline]
    pub fn copy_row(&self, i: usize, j0: usize, out: &mut [f32]) {
        assert!(
            i < self.rows && j0 + out.len() <= self.cols,
            "row {i}, columns {j0}..{} outside {}×{}",
            j0 + out.len(),
            self.rows,
            self.cols
        );
        copy_strided(
            self.data,
            i * self.row_stride + j0 * self.col_stride,
            self.col_stride,
            out,
        );
    }

    /// Copies `(i0 .. i0 + out.len(), j)` into `out` (as [`copy_row`](Self::copy_row), down a
    /// column).
    ///
    /// # Panics
    /// If the segment lies outside the matrix.
    #[inline]
    pub fn copy_column(&self, i0: usize, j: usize, out: &mut [f32]) {
        assert!(
            j < self.cols && i0 + out.len() <= self.rows,
            "rows {i0}..{}, column {j} outside {}×{}",
            i0 + out.len(),
            self.rows,
            self.cols
        );
        copy_strided(
            self.data,
            i0 * self.row_stride + j * self.col_stride,
            self.row_stride,
            out,
        );
    }
}

/// `out[c] = data[start + c · stride]`.
#[inline]
fn copy_strided(data: &[f32], start: usize, stride: usize, out: &mut [f32]) {
    if out.is_empty() {
        return;
    }
    if stride == 1 {
        out.copy_from_slice(&data[start..start + out.len()]);
    } else {
        let span = &data[start..=start + (out.len() - 1) * stride];
        for (o, v) in out.iter_mut().zip(span.iter().step_by(stride)) {
            *o = *v;
        }
    }
}
