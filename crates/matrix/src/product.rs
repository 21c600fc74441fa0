//! Matrix products: the backend trait, the CPU reference, chains and sinks.
//!
//! The hourly products are `(N x K) . (K x T)` with `T` up to 8760 and `N`
//! up to a whole image, so a product is never required to sit in memory:
//! it is handed, a band of whole rows at a time, to a [`BandSink`] (a file
//! writer, a per-row reducer, or a [`CollectSink`] when it does fit).
//!
//! Every backend implements [`Backend::dense_bands`], a dense product of
//! operands that have already been compacted; the shared default
//! [`Backend::multiply_into`] does the compaction first, as dctimestep does:
//! all-zero columns of the right operand (night hours), all-zero rows of the
//! left (pixels outside a fisheye's circle), and inner indices that are zero
//! on either side are skipped and the skipped outputs written as zeros.
//! Each component (R, G, B) is its own dot product.
//!
//! [`CpuBackend`] is the reference: `f64` accumulation, rayon over row
//! blocks, cache-blocked over hours. The GPU backend (crate `daylight-gpu`)
//! is tested against it.

use rayon::prelude::*;

use crate::error::MatrixError;
use crate::io::{MatrixWriter, RowWriter};
use crate::matrix::Matrix;

/// Receives a product in bands of whole rows, in row order.
pub trait BandSink {
    /// Called once, before any band, with the product's shape.
    fn begin(&mut self, rows: usize, cols: usize, ncomp: usize) -> Result<(), MatrixError> {
        let _ = (rows, cols, ncomp);
        Ok(())
    }

    /// Rows `first_row ..` of the product: whole rows, `cols * ncomp` values each.
    fn band(&mut self, first_row: usize, values: &[f32]) -> Result<(), MatrixError>;

    /// Called once after the last band.
    fn finish(&mut self) -> Result<(), MatrixError> {
        Ok(())
    }
}

/// Collects a product into a [`Matrix`] (for products that fit in memory).
#[derive(Default)]
pub struct CollectSink {
    matrix: Option<Matrix>,
}

impl CollectSink {
    /// An empty collector.
    pub fn new() -> Self {
        Self::default()
    }

    /// The collected matrix (after the product has run).
    pub fn into_matrix(self) -> Option<Matrix> {
        self.matrix
    }
}

impl BandSink for CollectSink {
    fn begin(&mut self, rows: usize, cols: usize, ncomp: usize) -> Result<(), MatrixError> {
        self.matrix = Some(Matrix::zeros(rows, cols, ncomp));
        Ok(())
    }

    fn band(&mut self, first_row: usize, values: &[f32]) -> Result<(), MatrixError> {
        let m = self
            .matrix
            .as_mut()
            .ok_or_else(|| MatrixError::backend("band before begin"))?;
        let w = m.cols() * m.ncomp();
        m.data_mut()[first_row * w..first_row * w + values.len()].copy_from_slice(values);
        Ok(())
    }
}

/// A sink made of a closure called with each band (e.g. a per-row reducer).
pub struct FnSink<F: FnMut(usize, &[f32]) -> Result<(), MatrixError>>(pub F);

impl<F: FnMut(usize, &[f32]) -> Result<(), MatrixError>> BandSink for FnSink<F> {
    fn band(&mut self, first_row: usize, values: &[f32]) -> Result<(), MatrixError> {
        (self.0)(first_row, values)
    }
}

impl BandSink for MatrixWriter {
    fn band(&mut self, _first_row: usize, values: &[f32]) -> Result<(), MatrixError> {
        self.write_rows(values)
    }
}

impl<W: std::io::Write> BandSink for RowWriter<W> {
    fn band(&mut self, _first_row: usize, values: &[f32]) -> Result<(), MatrixError> {
        self.write_rows(values)
    }
}

/// The callback a backend hands each band to: `(first_row, values)`.
pub type BandFn<'a> = dyn FnMut(usize, &[f32]) -> Result<(), MatrixError> + 'a;

/// Which rows, inner indices and columns of a product can contribute.
#[derive(Clone, Debug)]
pub struct ProductPlan {
    /// Rows of the left operand with any non-zero value.
    pub rows: Vec<usize>,
    /// Inner indices non-zero in both operands.
    pub inner: Vec<usize>,
    /// Columns of the right operand with any non-zero value (day hours).
    pub cols: Vec<usize>,
}

impl ProductPlan {
    /// Scans both operands (which must already agree in shape).
    pub fn new(a: &Matrix, b: &Matrix) -> Self {
        let nc = a.ncomp();
        let mut a_col_nz = vec![false; a.cols()];
        let mut rows = Vec::new();
        for r in 0..a.rows() {
            let row = a.row(r);
            let mut any = false;
            for (k, el) in row.chunks_exact(nc).enumerate() {
                if el.iter().any(|&v| v != 0.0) {
                    a_col_nz[k] = true;
                    any = true;
                }
            }
            if any {
                rows.push(r);
            }
        }
        let mut col_nz = vec![false; b.cols()];
        let mut inner = Vec::new();
        for (k, &nz) in a_col_nz.iter().enumerate().take(b.rows()) {
            if !nz {
                continue;
            }
            let mut any = false;
            for (t, el) in b.row(k).chunks_exact(nc).enumerate() {
                if el.iter().any(|&v| v != 0.0) {
                    col_nz[t] = true;
                    any = true;
                }
            }
            if any {
                inner.push(k);
            }
        }
        let cols = (0..b.cols()).filter(|&t| col_nz[t]).collect();
        ProductPlan { rows, inner, cols }
    }
}

/// Checks that `a . b` is defined; names the operands in the error.
pub fn check_product(
    a_name: &str,
    a: &Matrix,
    b_name: &str,
    b: &Matrix,
) -> Result<(), MatrixError> {
    if a.cols() != b.rows() {
        return Err(MatrixError::dimensions(format!(
            "{a_name} is {} but {b_name} is {}: {a_name} needs as many columns as {b_name} has rows",
            a.shape(),
            b.shape()
        )));
    }
    if a.ncomp() != b.ncomp() {
        return Err(MatrixError::dimensions(format!(
            "{a_name} has {} components but {b_name} has {}",
            a.ncomp(),
            b.ncomp()
        )));
    }
    Ok(())
}

/// A product engine. Implementations differ only in [`Backend::dense_bands`];
/// compaction, banding and the sink protocol are shared.
pub trait Backend: Send + Sync {
    /// A short description, e.g. `cpu (rayon, 2 threads)` or the adapter's name.
    fn name(&self) -> String;

    /// Dense `a . b` for compacted operands (`a` is `m x k`, `b` is `k x n`,
    /// same `ncomp`), delivered as bands of at most `band_rows` whole rows,
    /// in order, to `emit(first_row, values)`.
    fn dense_bands(
        &self,
        a: &Matrix,
        b: &Matrix,
        band_rows: usize,
        emit: &mut BandFn<'_>,
    ) -> Result<(), MatrixError>;

    /// Bytes of output one band may take in host memory (bounds the memory
    /// of a product whatever its size).
    fn band_bytes(&self) -> usize {
        32 << 20
    }

    /// `a . b` streamed into `sink` in bands of whole rows, skipping what
    /// is zero (see the module doc).
    fn multiply_into(
        &self,
        a: &Matrix,
        b: &Matrix,
        sink: &mut dyn BandSink,
    ) -> Result<(), MatrixError> {
        check_product("left operand", a, "right operand", b)?;
        let nc = a.ncomp();
        let (rows, cols) = (a.rows(), b.cols());
        sink.begin(rows, cols, nc)?;
        let w = cols * nc;
        let band_rows = (self.band_bytes() / (w.max(1) * 4)).clamp(1, rows.max(1));
        let plan = ProductPlan::new(a, b);
        let mut asm = RowAssembler::new(sink, w, band_rows);
        if !plan.rows.is_empty() && !plan.inner.is_empty() && !plan.cols.is_empty() {
            let ac = compact(a, &plan.rows, &plan.inner);
            let bc = compact(b, &plan.inner, &plan.cols);
            let cw = plan.cols.len() * nc;
            self.dense_bands(&ac, &bc, band_rows, &mut |first, values| {
                for (i, crow) in values.chunks_exact(cw).enumerate() {
                    // Columns skipped (night) stay zero in the row.
                    let full = asm.row(plan.rows[first + i])?;
                    for (j, &t) in plan.cols.iter().enumerate() {
                        full[t * nc..(t + 1) * nc].copy_from_slice(&crow[j * nc..(j + 1) * nc]);
                    }
                }
                Ok(())
            })?;
        }
        asm.finish(rows)?;
        sink.finish()
    }

    /// `a . b` as a matrix in memory.
    fn multiply(&self, a: &Matrix, b: &Matrix) -> Result<Matrix, MatrixError> {
        let mut sink = CollectSink::new();
        self.multiply_into(a, b, &mut sink)?;
        Ok(sink.into_matrix().expect("multiply_into calls begin"))
    }
}

/// The sub-matrix of rows `rows` and columns `cols`.
fn compact(m: &Matrix, rows: &[usize], cols: &[usize]) -> Matrix {
    if rows.len() == m.rows() && cols.len() == m.cols() {
        return m.clone();
    }
    let nc = m.ncomp();
    let mut out = Vec::with_capacity(rows.len() * cols.len() * nc);
    for &r in rows {
        for &c in cols {
            out.extend_from_slice(m.element(r, c));
        }
    }
    Matrix::from_vec(rows.len(), cols.len(), nc, out).expect("sizes match")
}

/// Gathers the non-zero rows of a product, fills the zero rows between
/// them, and hands the sink bands of at most `band_rows` rows.
struct RowAssembler<'a> {
    sink: &'a mut dyn BandSink,
    width: usize,
    band_rows: usize,
    buf: Vec<f32>,
    first: usize,
}

impl<'a> RowAssembler<'a> {
    fn new(sink: &'a mut dyn BandSink, width: usize, band_rows: usize) -> Self {
        RowAssembler {
            sink,
            width,
            band_rows,
            buf: Vec::with_capacity(width * band_rows),
            first: 0,
        }
    }

    fn flush(&mut self) -> Result<(), MatrixError> {
        if !self.buf.is_empty() {
            self.sink.band(self.first, &self.buf)?;
            self.first += self.buf.len() / self.width.max(1);
            self.buf.clear();
        }
        Ok(())
    }

    fn pad_to(&mut self, row: usize) -> Result<(), MatrixError> {
        while self.first + self.buf.len() / self.width.max(1) < row {
            self.buf.resize(self.buf.len() + self.width, 0.0);
            if self.buf.len() >= self.width * self.band_rows {
                self.flush()?;
            }
        }
        Ok(())
    }

    /// A zeroed row `row` (after any rows before it) for the caller to
    /// fill. A full band goes to the sink before the next row is given out.
    fn row(&mut self, row: usize) -> Result<&mut [f32], MatrixError> {
        if self.buf.len() >= self.width * self.band_rows {
            self.flush()?;
        }
        self.pad_to(row)?;
        let start = self.buf.len();
        self.buf.resize(start + self.width, 0.0);
        Ok(&mut self.buf[start..])
    }

    fn finish(mut self, rows: usize) -> Result<(), MatrixError> {
        if self.width == 0 {
            return Ok(());
        }
        self.pad_to(rows)?;
        self.flush()
    }
}

/// The CPU reference backend: rayon over blocks of rows, `f64` accumulation.
#[derive(Clone, Debug, Default)]
pub struct CpuBackend {
    band_bytes: Option<usize>,
}

/// Rows of the left operand processed together (register block).
const ROW_BLOCK: usize = 4;
/// Hours are padded to a multiple of the widest register block.
const HOUR_PAD: usize = 8;
/// Hours per cache tile: one component of a tile of the right operand
/// (`k x HOUR_TILE` doubles, 300 KB at k = 146) stays in L2 while every
/// row block of a task uses it.
const HOUR_TILE: usize = 256;
/// Rows per parallel task: the right operand is streamed from memory once
/// per task, so tasks are many row blocks tall.
const TASK_ROWS: usize = 64;

impl CpuBackend {
    /// The default CPU backend.
    pub fn new() -> Self {
        Self::default()
    }

    /// A CPU backend whose output bands hold at most `bytes` (tests use tiny
    /// bands to exercise the streaming path).
    pub fn with_band_bytes(bytes: usize) -> Self {
        CpuBackend {
            band_bytes: Some(bytes),
        }
    }
}

impl Backend for CpuBackend {
    fn name(&self) -> String {
        format!("cpu (rayon, {} threads)", rayon::current_num_threads())
    }

    fn band_bytes(&self) -> usize {
        self.band_bytes.unwrap_or(32 << 20)
    }

    fn dense_bands(
        &self,
        a: &Matrix,
        b: &Matrix,
        band_rows: usize,
        emit: &mut BandFn<'_>,
    ) -> Result<(), MatrixError> {
        let (m, k, n, nc) = (a.rows(), a.cols(), b.cols(), a.ncomp());
        // Planar f64 copies: per component, contiguous over hours, padded
        // to whole register blocks so the inner loop has no tails.
        let np = n.div_ceil(HOUR_PAD) * HOUR_PAD;
        let bp: Vec<Vec<f64>> = (0..nc)
            .map(|c| {
                let mut p = vec![0f64; k * np];
                for kk in 0..k {
                    let row = b.row(kk);
                    for t in 0..n {
                        p[kk * np + t] = row[t * nc + c] as f64;
                    }
                }
                p
            })
            .collect();
        let mut out = vec![0f32; band_rows.min(m) * n * nc];
        let mut r0 = 0;
        while r0 < m {
            let r1 = (r0 + band_rows).min(m);
            let band = &mut out[..(r1 - r0) * n * nc];
            band.par_chunks_mut(TASK_ROWS * n * nc)
                .enumerate()
                .for_each(|(task, chunk)| {
                    let rows = chunk.len() / (n * nc);
                    let job = Task {
                        a,
                        bp: &bp,
                        r0: r0 + task * TASK_ROWS,
                        rows,
                        k,
                        n,
                        np,
                        nc,
                    };
                    job.run(chunk);
                });
            emit(r0, band)?;
            r0 = r1;
        }
        Ok(())
    }
}

/// One parallel task: rows `r0 .. r0 + rows` of the product.
struct Task<'a> {
    a: &'a Matrix,
    /// The right operand, planar per component, `k x np` doubles each.
    bp: &'a [Vec<f64>],
    r0: usize,
    rows: usize,
    k: usize,
    n: usize,
    np: usize,
    nc: usize,
}

impl Task<'_> {
    /// Runs the task with AVX2 and FMA where the CPU has them. The kernel
    /// is one generic function compiled twice; only the register block
    /// width and the use of fused multiply-add differ. (An AVX-512 build of
    /// the same loop came out scalar from LLVM, so it is not offered.)
    #[allow(unsafe_code)]
    fn run(&self, out: &mut [f32]) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                // SAFETY: the CPU has AVX2 and FMA, checked just above.
                return unsafe { self.run_avx2(out) };
            }
        }
        self.kernel::<4, false>(out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn run_avx2(&self, out: &mut [f32]) {
        self.kernel::<8, true>(out)
    }

    /// For each component and each tile of hours, every row block of the
    /// task sweeps the tile (which stays in cache) with `ROW_BLOCK x HB`
    /// accumulators held in registers.
    #[inline(always)]
    fn kernel<const HB: usize, const FMA: bool>(&self, out: &mut [f32]) {
        let (k, n, np, nc) = (self.k, self.n, self.np, self.nc);
        let blocks = self.rows.div_ceil(ROW_BLOCK);
        // a, per component and row block: k x ROW_BLOCK doubles, zero-padded.
        let mut av = vec![[0f64; ROW_BLOCK]; k * blocks];
        for c in 0..nc {
            for blk in 0..blocks {
                for (kk, slot) in av[blk * k..(blk + 1) * k].iter_mut().enumerate() {
                    for (r, v) in slot.iter_mut().enumerate() {
                        let row = blk * ROW_BLOCK + r;
                        *v = if row < self.rows {
                            self.a.element(self.r0 + row, kk)[c] as f64
                        } else {
                            0.0
                        };
                    }
                }
            }
            let b = &self.bp[c];
            let mut t0 = 0;
            while t0 < np {
                let t1 = (t0 + HOUR_TILE).min(np);
                for blk in 0..blocks {
                    let a_blk = &av[blk * k..(blk + 1) * k];
                    let nrows = (self.rows - blk * ROW_BLOCK).min(ROW_BLOCK);
                    let mut t = t0;
                    while t < t1 {
                        let mut acc = [[0f64; HB]; ROW_BLOCK];
                        for (kk, a4) in a_blk.iter().enumerate() {
                            let bs: &[f64; HB] =
                                b[kk * np + t..kk * np + t + HB].try_into().expect("padded");
                            for r in 0..ROW_BLOCK {
                                for j in 0..HB {
                                    acc[r][j] = if FMA {
                                        a4[r].mul_add(bs[j], acc[r][j])
                                    } else {
                                        acc[r][j] + a4[r] * bs[j]
                                    };
                                }
                            }
                        }
                        for (r, accr) in acc.iter().enumerate().take(nrows) {
                            let row = blk * ROW_BLOCK + r;
                            for (j, &v) in accr.iter().enumerate() {
                                if t + j < n {
                                    out[(row * n + t + j) * nc + c] = v as f32;
                                }
                            }
                        }
                        t += HB;
                    }
                }
                t0 = t1;
            }
        }
    }
}

/// The naive product in `f64`, element by element: the test oracle.
pub fn multiply_naive_f64(a: &Matrix, b: &Matrix) -> Result<Vec<f64>, MatrixError> {
    check_product("A", a, "B", b)?;
    let (m, k, n, nc) = (a.rows(), a.cols(), b.cols(), a.ncomp());
    let mut out = vec![0f64; m * n * nc];
    for r in 0..m {
        for t in 0..n {
            for c in 0..nc {
                let mut s = 0f64;
                for kk in 0..k {
                    s += a.element(r, kk)[c] as f64 * b.element(kk, t)[c] as f64;
                }
                out[(r * n + t) * nc + c] = s;
            }
        }
    }
    Ok(out)
}

/// The cheapest parenthesisation of a chain of products, by the classic
/// dynamic programme over multiply-adds. `dims[i]` is `(rows, cols)` of
/// operand `i`; the cost of the last operand's columns counts only its
/// non-zero columns when `active_cols` says so. Returns `split[i][j]`: the
/// chain `i..=j` is `(i..=s) . (s+1..=j)` with `s = split[i][j]`.
pub fn chain_order(dims: &[(usize, usize)], active_cols: Option<usize>) -> Vec<Vec<usize>> {
    let n = dims.len();
    let mut cost = vec![vec![0u128; n]; n];
    let mut split = vec![vec![0usize; n]; n];
    let cols_of = |j: usize| {
        if j == n - 1 {
            active_cols.unwrap_or(dims[j].1)
        } else {
            dims[j].1
        }
    };
    for len in 2..=n {
        for i in 0..=n - len {
            let j = i + len - 1;
            cost[i][j] = u128::MAX;
            for s in i..j {
                let c = cost[i][s]
                    + cost[s + 1][j]
                    + dims[i].0 as u128 * dims[s].1 as u128 * cols_of(j) as u128;
                if c < cost[i][j] {
                    cost[i][j] = c;
                    split[i][j] = s;
                }
            }
        }
    }
    split
}

/// Checks that every neighbouring pair of a chain can be multiplied.
pub fn check_chain(operands: &[(&str, &Matrix)]) -> Result<(), MatrixError> {
    if operands.is_empty() {
        return Err(MatrixError::dimensions("an empty product"));
    }
    for w in operands.windows(2) {
        check_product(w[0].0, w[0].1, w[1].0, w[1].1)?;
    }
    Ok(())
}

/// `M0 . M1 . ... . Mn` streamed into `sink`, associated the cheap way
/// ([`chain_order`]). Intermediate products are small (the wide operand is
/// the last, the sky) and stay in memory; the final one streams. Operands
/// are named for errors ("V is 192x145 but T is 146x145").
pub fn multiply_chain_into(
    backend: &dyn Backend,
    operands: &[(&str, &Matrix)],
    sink: &mut dyn BandSink,
) -> Result<(), MatrixError> {
    check_chain(operands)?;
    let last = operands[operands.len() - 1].1;
    // A sun-only sky (at most one non-zero patch per hour) is never
    // multiplied densely: the product with it is a gather.
    if operands.len() > 1 {
        if let Ok(sun) = crate::sun::SunSky::from_dense(last) {
            let prefix = &operands[..operands.len() - 1];
            let left = if prefix.len() == 1 {
                prefix[0].1.clone()
            } else {
                let dims: Vec<_> = prefix.iter().map(|(_, m)| (m.rows(), m.cols())).collect();
                let split = chain_order(&dims, None);
                eval_chain(backend, prefix, &split, 0, prefix.len() - 1)?
            };
            return sun.product_into(&left, backend.band_bytes(), sink);
        }
    }
    if operands.len() == 1 {
        sink.begin(last.rows(), last.cols(), last.ncomp())?;
        sink.band(0, last.data())?;
        return sink.finish();
    }
    let active = (0..last.cols())
        .filter(|&t| !last.column_is_zero(t))
        .count();
    let dims: Vec<_> = operands.iter().map(|(_, m)| (m.rows(), m.cols())).collect();
    let split = chain_order(&dims, Some(active));
    let n = operands.len();
    let s = split[0][n - 1];
    let left = eval_chain(backend, operands, &split, 0, s)?;
    let right = eval_chain(backend, operands, &split, s + 1, n - 1)?;
    backend.multiply_into(&left, &right, sink)
}

fn eval_chain(
    backend: &dyn Backend,
    ops: &[(&str, &Matrix)],
    split: &[Vec<usize>],
    i: usize,
    j: usize,
) -> Result<Matrix, MatrixError> {
    if i == j {
        return Ok(ops[i].1.clone());
    }
    let s = split[i][j];
    let l = eval_chain(backend, ops, split, i, s)?;
    let r = eval_chain(backend, ops, split, s + 1, j)?;
    backend.multiply(&l, &r)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f32 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 40) as f32) / (1u64 << 24) as f32
    }

    fn random(rows: usize, cols: usize, seed: u64) -> Matrix {
        let mut s = seed;
        Matrix::from_fn(rows, cols, |_, _| [lcg(&mut s), lcg(&mut s), lcg(&mut s)])
    }

    #[test]
    fn cpu_equals_naive_with_tails_and_bands() {
        let a = random(7, 13, 1);
        let b = random(13, 19, 2);
        let want = multiply_naive_f64(&a, &b).unwrap();
        for be in [
            CpuBackend::new(),
            CpuBackend::with_band_bytes(19 * 3 * 4 * 2),
        ] {
            let got = be.multiply(&a, &b).unwrap();
            for (g, w) in got.data().iter().zip(&want) {
                assert!(
                    (*g as f64 - w).abs() <= 1e-6 * w.abs().max(1e-30),
                    "{g} vs {w}"
                );
            }
        }
    }

    #[test]
    fn zero_rows_and_columns_are_skipped_and_written_as_zero() {
        let mut a = random(5, 4, 3);
        a.row_mut(2).fill(0.0);
        let mut b = random(4, 6, 4);
        for r in 0..4 {
            b.element_mut(r, 1).fill(0.0);
            b.element_mut(r, 5).fill(0.0);
        }
        let plan = ProductPlan::new(&a, &b);
        assert_eq!(plan.rows, vec![0, 1, 3, 4]);
        assert_eq!(plan.cols, vec![0, 2, 3, 4]);
        let got = CpuBackend::with_band_bytes(1).multiply(&a, &b).unwrap();
        let want = multiply_naive_f64(&a, &b).unwrap();
        for (g, w) in got.data().iter().zip(&want) {
            assert!((*g as f64 - w).abs() <= 1e-6 * w.abs().max(1e-30));
        }
        assert!(got.row_is_zero(2));
    }

    #[test]
    fn chain_prefers_the_cheap_association() {
        // Few sensors: (V.T.D).S. An image: V.((T.D).S), which is cheaper
        // than dctimestep's fixed V.(T.(D.S)) (T.D is only 145x145x146).
        let s = chain_order(&[(10, 145), (145, 145), (145, 146), (146, 8760)], None);
        assert_eq!(s[0][3], 2);
        let s = chain_order(&[(65536, 145), (145, 145), (145, 146), (146, 8760)], None);
        assert_eq!(s[0][3], 0);
        assert_eq!(s[1][3], 2);
    }

    #[test]
    fn chain_errors_name_operands() {
        let v = Matrix::zeros(192, 145, 3);
        let t = Matrix::zeros(146, 145, 3);
        let mut sink = CollectSink::new();
        let e = multiply_chain_into(&CpuBackend::new(), &[("V", &v), ("T", &t)], &mut sink)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("V is 192x145 but T is 146x145"), "{e}");
    }

    #[test]
    fn a_sun_only_sky_is_gathered_and_equals_the_dense_product() {
        let cds = random(4, 9, 9);
        let mut sun = Matrix::zeros(9, 5, 3);
        sun.element_mut(3, 0).copy_from_slice(&[1e6, 2e6, 3e6]);
        sun.element_mut(8, 2).copy_from_slice(&[5.0, 5.0, 5.0]);
        sun.element_mut(3, 4).copy_from_slice(&[0.5, 0.5, 0.5]);
        let cpu = CpuBackend::new();
        let mut sink = CollectSink::new();
        multiply_chain_into(&cpu, &[("Cds", &cds), ("Ssun", &sun)], &mut sink).unwrap();
        assert_eq!(
            sink.into_matrix().unwrap(),
            cpu.multiply(&cds, &sun).unwrap()
        );
    }

    #[test]
    fn chain_equals_stepwise_product() {
        let ops = [
            random(3, 5, 5),
            random(5, 4, 6),
            random(4, 6, 7),
            random(6, 9, 8),
        ];
        let cpu = CpuBackend::new();
        let named: Vec<_> = ops.iter().map(|m| ("M", m)).collect();
        let mut sink = CollectSink::new();
        multiply_chain_into(&cpu, &named, &mut sink).unwrap();
        let got = sink.into_matrix().unwrap();
        let step = cpu
            .multiply(
                &ops[0],
                &cpu.multiply(&ops[1], &cpu.multiply(&ops[2], &ops[3]).unwrap())
                    .unwrap(),
            )
            .unwrap();
        for (g, w) in got.data().iter().zip(step.data()) {
            assert!((g - w).abs() <= 1e-5 * w.abs().max(1e-20));
        }
    }
}
