//! Exact area-coverage rasterisation by signed-area accumulation: every polygon edge adds
//! the signed area it sweeps to an accumulation buffer; a running sum along each row then
//! gives each pixel's covered fraction. Cost is proportional to the edges' length in pixels,
//! with no per-scanline sorting, which is what makes the 224x224 network input cheap.
//!
//! Polygons are oriented consistently before accumulating, so the shapes of one layer add
//! up: abutting shapes (road chunks, neighbouring lanes) meet without seams, overlaps clamp
//! to full coverage.

/// Accumulation buffer for one layer at a time: `rows` rows of `W` cells, of which the
/// first `cols + 2` are used (a shape's area spills up to two cells past the last column).
pub struct CoverageAccumulator {
    cols: usize,
    rows: usize,
    /// `cols`, `rows` as f32 (u64 -> f32 is a multi-instruction conversion).
    cols_f: f32,
    rows_f: f32,
    acc: Vec<[f32; W]>,
    /// Touched cells per row: a bit per `BLOCK`-column block.
    dirty: Vec<u64>,
    /// Touched rows r0..r1.
    r0: usize,
    r1: usize,
}

/// Buffer row length: a power of two, so cell indices masked with `W - 1` (a no-op: they
/// are at most `cols + 1`) need no bounds checks in the edge loop.
const W: usize = 256;

/// Columns per dirty-tracking block.
const BLOCK: usize = 8;

/// Bits of the blocks that hold columns lo..hi.
#[inline]
fn blocks(lo: usize, hi: usize) -> u64 {
    let (b0, b1) = (lo / BLOCK, (hi - 1) / BLOCK);
    (u64::MAX >> (63 - b1)) & (u64::MAX << b0)
}

/// Truncation towards zero of `x`, which must be finite and within a few cells of the grid
/// (every caller passes a clamped y or an x interpolated between clamped ends; see
/// `add_line`).
#[inline(always)]
fn trunc(x: f32) -> i32 {
    debug_assert!(x.is_finite() && x.abs() < 1e7, "{x}");
    // SAFETY: finite and far inside i32's range (above). The saturating `as i32` adds two
    // compares and two conditional moves to each of these conversions: a quarter of the
    // accumulator's time.
    unsafe { x.to_int_unchecked::<i32>() }
}

/// ceil for x in [0, 1e7) without a libm call (the baseline x86-64 target has no
/// roundss); f32 -> i32 truncation is the cheapest float -> int conversion there.
#[inline(always)]
fn ceil_i32(x: f32) -> i32 {
    let t = trunc(x);
    t + ((t as f32) < x) as i32
}

/// `a.min(b)` for operands that are not NaN: one `minss` (`f32::min` adds NaN handling).
#[inline(always)]
fn min(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// `a.max(b)` for operands that are not NaN.
#[inline(always)]
fn max(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

impl CoverageAccumulator {
    pub fn new(cols: usize, rows: usize) -> CoverageAccumulator {
        // (The dirty masks' 64 blocks of `BLOCK` columns cover a whole row too.)
        const _: () = assert!(W <= 64 * BLOCK);
        assert!(cols + 2 <= W, "at most {} columns", W - 2);
        CoverageAccumulator {
            cols,
            rows,
            cols_f: cols as f32,
            rows_f: rows as f32,
            acc: vec![[0.0; W]; rows],
            dirty: vec![0; rows],
            r0: usize::MAX,
            r1: 0,
        }
    }

    /// Adds a closed polygon (any orientation; made counter-clockwise in y-down terms).
    pub fn add_polygon(&mut self, pts: &[[f32; 2]]) {
        let n = pts.len();
        if n < 3 {
            return;
        }
        // Twice the signed area (shoelace); orient so every polygon contributes +1 inside.
        let mut area2 = 0.0f32;
        let mut a = pts[n - 1];
        for &b in pts {
            area2 += a[0] * b[1] - b[0] * a[1];
            a = b;
        }
        // A vertex that is not finite (or so far out that a product overflows) makes the
        // sum inf or NaN: such polygons are dropped, so every edge below has finite ends.
        if area2 == 0.0 || !area2.is_finite() {
            return;
        }
        let sign = if area2 > 0.0 { 1.0 } else { -1.0 };
        let mut a = pts[n - 1];
        for &b in pts {
            self.add_edge_clipped(a, b, sign);
            a = b;
        }
    }

    /// Splits an edge at x = 0 and x = cols; parts left of the grid run along its left
    /// border, where their area still counts for the pixels inside; parts right of it are
    /// dropped.
    #[inline]
    fn add_edge_clipped(&mut self, a: [f32; 2], b: [f32; 2], sign: f32) {
        let w = self.cols_f;
        if a[0] >= 0.0 && a[0] <= w && b[0] >= 0.0 && b[0] <= w {
            self.add_line(a, b, sign); // the common case: inside
            return;
        }
        self.add_edge_split(a, b, sign, w);
    }

    #[inline(never)]
    fn add_edge_split(&mut self, a: [f32; 2], b: [f32; 2], sign: f32, w: f32) {
        if (a[1] < 0.0 && b[1] < 0.0) || (a[1] >= self.rows_f && b[1] >= self.rows_f) {
            return; // above or below the grid: no row to touch
        }
        if a[0] >= w && b[0] >= w {
            // Right of the grid: its area lies beyond the last column, where no pixel
            // reads it (`drain` carries the running sum to the row's end instead).
            return;
        }
        let mut cuts = [0.0f32, 1.0, 1.0, 1.0];
        let mut k = 1;
        for xc in [0.0, w] {
            if (a[0] - xc) * (b[0] - xc) < 0.0 {
                let t = (xc - a[0]) / (b[0] - a[0]);
                cuts[k] = t;
                k += 1;
            }
        }
        cuts[k] = 1.0;
        if k == 3 && cuts[1] > cuts[2] {
            cuts.swap(1, 2);
        }
        let at = |t: f32| [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
        for i in 0..k {
            let (p, q) = (
                if i == 0 { a } else { at(cuts[i]) },
                if i + 1 == k { b } else { at(cuts[i + 1]) },
            );
            if p[0] + q[0] >= 2.0 * w {
                continue; // the part right of the grid
            }
            if p[0] + q[0] <= 0.0 {
                self.add_left(p[1], q[1], sign); // the part left of the grid
                continue;
            }
            let p = [p[0].clamp(0.0, w), p[1]];
            let q = [q[0].clamp(0.0, w), q[1]];
            self.add_line(p, q, sign);
        }
    }

    /// An edge left of the grid, from y `p` to `q`: as the edge along x = 0 it clamps to,
    /// each row's share goes to its first cell (where the running sum starts).
    fn add_left(&mut self, p: f32, q: f32, sign: f32) {
        let (dir, p, q) = if p < q { (sign, p, q) } else { (-sign, q, p) };
        let rows = self.rows_f;
        if !(q > 0.0 && p < rows && p < q) {
            return;
        }
        let (y_top, y_bot) = (max(p, 0.0), min(q, rows));
        let (r0, r1) = (trunc(y_top), ceil_i32(y_bot));
        if r0 >= r1 {
            return;
        }
        let (r0, r1) = (r0 as usize, r1 as usize);
        self.r0 = self.r0.min(r0);
        self.r1 = self.r1.max(r1);
        let mut ya = y_top;
        let mut row_end = r0 as f32 + 1.0;
        for (row, dirty) in (r0..r1).zip(&mut self.dirty[r0..r1]) {
            let yb = min(row_end, y_bot);
            self.acc[row][0] += (yb - ya) * dir;
            *dirty |= 1;
            (ya, row_end) = (yb, row_end + 1.0);
        }
    }

    /// One edge with x inside [0, cols]: per pixel row, the signed area it leaves to its
    /// right, spread over the cells it crosses.
    #[inline(always)]
    fn add_line(&mut self, p: [f32; 2], q: [f32; 2], sign: f32) {
        if p[1] == q[1] {
            return;
        }
        let (dir, p, q) = if p[1] < q[1] {
            (sign, p, q)
        } else {
            (-sign, q, p)
        };
        let rows = self.rows_f;
        // (Also rejects NaN.)
        if !(q[1] > 0.0 && p[1] < rows) {
            return;
        }
        let dxdy = (q[0] - p[0]) / (q[1] - p[1]);
        if !dxdy.is_finite() {
            return; // a run of x in a sliver of a row: no area (and x would not be finite)
        }
        // The ends are finite (`add_polygon` rejects non-finite vertices) with x in
        // [0, cols], and x is interpolated between them below: every value `trunc` gets is
        // finite and within a rounding error of the grid.
        let y_top = max(p[1], 0.0);
        let y_bot = min(q[1], rows);
        // y_top, y_bot in [0, rows]: truncation is floor.
        let r0 = trunc(y_top);
        let r1 = ceil_i32(y_bot);
        if r0 >= r1 {
            return;
        }
        let (r0, r1) = (r0 as usize, r1 as usize);
        self.r0 = self.r0.min(r0);
        self.r1 = self.r1.max(r1);
        // Row by row, with the row's top and bottom as running f32 values (no int -> float
        // conversion per row) and x at both from the edge's start (no drift).
        let mut ya = y_top;
        let mut xa = p[0] + (ya - p[1]) * dxdy;
        let mut row_end = r0 as f32 + 1.0;
        for (line, dirty) in self.acc[r0..r1].iter_mut().zip(&mut self.dirty[r0..r1]) {
            let yb = min(row_end, y_bot);
            let xb = p[0] + (yb - p[1]) * dxdy;
            let d = (yb - ya) * dir;
            let (x0, x1) = if xa < xb { (xa, xb) } else { (xb, xa) };
            (ya, xa, row_end) = (yb, xb, row_end + 1.0);
            // x0 >= 0 (up to rounding, where truncation still gives 0): truncation is floor.
            let c0 = trunc(x0);
            let x0i = c0 as f32;
            let c0 = c0 as usize & (W - 1);
            if x1 <= x0i + 1.0 {
                // Within one cell: its share right of the mean x carries to the next cell.
                let xm = 0.5 * (x0 + x1) - x0i;
                let c1 = (c0 + 1) & (W - 1);
                line[c0] += d * (1.0 - xm);
                line[c1] += d * xm;
                *dirty |= (1 << (c0 / BLOCK)) | (1 << (c1 / BLOCK));
            } else {
                let c1 = ceil_i32(x1) as usize & (W - 1); // one past the last crossed cell
                let s = 1.0 / (x1 - x0);
                let f0 = x0 - x0i;
                let a0 = 0.5 * s * (1.0 - f0) * (1.0 - f0);
                let f1 = x1 - c1 as f32 + 1.0;
                let am = 0.5 * s * f1 * f1;
                line[c0] += d * a0;
                if c1 == c0 + 2 {
                    line[c0 + 1] += d * (1.0 - a0 - am);
                } else {
                    let a1 = s * (1.5 - f0);
                    line[c0 + 1] += d * (a1 - a0);
                    for c in &mut line[c0 + 2..c1 - 1] {
                        *c += d * s;
                    }
                    let a2 = a1 + (c1 - c0 - 3) as f32 * s;
                    line[c1 - 1] += d * (1.0 - a2 - am);
                }
                line[c1] += d * am;
                *dirty |= blocks(c0, c1 + 1);
            }
        }
    }

    /// Resolves the layer: calls `f(index, run)` for runs of pixels of one row (index =
    /// row * cols + col of the run's first pixel; coverages in [0, 1], mostly > 0) and
    /// clears the buffer. Runs of touched blocks come cell by cell, the untouched blocks
    /// between them (inside a shape) as one constant run.
    pub fn drain(&mut self, mut f: impl FnMut(usize, Run<'_>)) {
        let mut run = [0f32; RUN];
        let cols = self.cols;
        for row in self.r0..self.r1.min(self.rows) {
            let mut dirty = std::mem::take(&mut self.dirty[row]);
            if dirty == 0 {
                continue;
            }
            let line = &mut self.acc[row];
            let out = row * cols;
            let mut sum = 0.0f32;
            let mut b = dirty.trailing_zeros() as usize;
            loop {
                // Blocks b..e are touched: resolve them cell by cell.
                let e = b + (dirty >> b).trailing_ones() as usize;
                let (c0, c1) = ((b * BLOCK).min(cols), (e * BLOCK).min(cols));
                let mut c = c0;
                while c < c1 {
                    let ce = (c + RUN).min(c1);
                    for (r, v) in run.iter_mut().zip(&mut line[c..ce]) {
                        sum += *v;
                        *v = 0.0;
                        *r = sum.abs().min(1.0);
                    }
                    f(out + c, Run::Cells(&run[..ce - c]));
                    c = ce;
                }
                dirty &= if e >= 64 { 0 } else { u64::MAX << e };
                if dirty == 0 {
                    // Shapes that leave the grid on the right (their right edges are not
                    // accumulated) cover the rest of the row.
                    let a = sum.abs().min(1.0);
                    if c1 < cols && a > 1e-4 {
                        f(out + c1, Run::Constant(cols - c1, a));
                    }
                    break;
                }
                // Untouched blocks e..b at the running sum (inside a shape) or skipped.
                b = dirty.trailing_zeros() as usize;
                let (k0, k1) = (c1, (b * BLOCK).min(cols));
                let a = sum.abs().min(1.0);
                if k1 > k0 && a > 1e-4 {
                    f(out + k0, Run::Constant(k1 - k0, a));
                }
            }
            // Contributions beyond the last column (edges clamped to the right border).
            for v in &mut line[cols..cols + 2] {
                *v = 0.0;
            }
        }
        self.r0 = usize::MAX;
        self.r1 = 0;
    }
}

/// Most cells [`CoverageAccumulator::drain`] hands over at once.
const RUN: usize = 64;

/// A run of resolved coverage.
#[derive(Clone, Copy)]
pub enum Run<'a> {
    /// One coverage per pixel.
    Cells(&'a [f32]),
    /// `len` pixels at the same coverage.
    Constant(usize, f32),
}

#[cfg(test)]
mod tests {
    use super::*;

    fn render(polys: &[&[[f32; 2]]], cols: usize, rows: usize) -> Vec<f32> {
        let mut acc = CoverageAccumulator::new(cols, rows);
        for p in polys {
            acc.add_polygon(p);
        }
        let mut out = vec![0.0; cols * rows];
        acc.drain(|i, run| match run {
            Run::Cells(c) => out[i..i + c.len()].copy_from_slice(c),
            Run::Constant(n, a) => out[i..i + n].fill(a),
        });
        assert!(acc.acc.iter().flatten().all(|&v| v == 0.0), "drain clears");
        out
    }

    #[test]
    fn axis_aligned_rectangle_has_exact_fractional_edges() {
        let out = render(
            &[&[[1.25, 2.0], [3.5, 2.0], [3.5, 4.0], [1.25, 4.0]]],
            10,
            10,
        );
        assert!((out.iter().sum::<f32>() - 4.5).abs() < 1e-4);
        assert!((out[2 * 10 + 1] - 0.75).abs() < 1e-5);
        assert!((out[2 * 10 + 2] - 1.0).abs() < 1e-5);
        assert!((out[3 * 10 + 3] - 0.5).abs() < 1e-5);
        assert_eq!(out[4 * 10 + 2], 0.0);
    }

    #[test]
    fn triangle_area_and_either_orientation() {
        let t = [[0.5, 0.5], [8.5, 0.5], [0.5, 8.5]];
        let mut r = t;
        r.reverse();
        for p in [t, r] {
            let out = render(&[&p], 10, 10);
            assert!((out.iter().sum::<f32>() - 32.0).abs() < 1e-3);
            // A pixel the hypotenuse cuts in half.
            assert!((out[4 * 10 + 4] - 0.5).abs() < 1e-4, "{}", out[44]);
        }
    }

    #[test]
    fn abutting_shapes_have_no_seam_and_overlaps_clamp() {
        let a = [[1.0, 1.0], [4.3, 1.0], [4.3, 5.0], [1.0, 5.0]];
        let b = [[4.3, 1.0], [8.0, 1.0], [8.0, 5.0], [4.3, 5.0]];
        let out = render(&[&a, &b], 10, 10);
        assert!((out[2 * 10 + 4] - 1.0).abs() < 1e-5);
        // Overlap: a second box over a's right edge (union area 3.3*4 + 1.7*2).
        let c = [[2.0, 2.0], [6.0, 2.0], [6.0, 4.0], [2.0, 4.0]];
        let out = render(&[&a, &c], 10, 10);
        assert!(
            (out.iter().sum::<f32>() - 16.6).abs() < 1e-3,
            "{}",
            out.iter().sum::<f32>()
        );
    }

    #[test]
    fn clipped_shapes_keep_the_visible_part() {
        // A square half outside on every side: the whole 10x10 grid covered.
        let out = render(
            &[&[[-5.0, -5.0], [15.0, -5.0], [15.0, 15.0], [-5.0, 15.0]]],
            10,
            10,
        );
        assert!(out.iter().all(|&v| (v - 1.0).abs() < 1e-5));
        // A triangle leaving on the right (its right edges are dropped; the rows carry the
        // coverage to the border): visible area 50 - 12.5, cut pixels exact.
        let out = render(&[&[[5.0, 0.0], [15.0, 10.0], [5.0, 10.0]]], 10, 10);
        assert!(
            (out.iter().sum::<f32>() - 37.5).abs() < 1e-3,
            "{}",
            out.iter().sum::<f32>()
        );
        assert!((out[2 * 10 + 7] - 0.5).abs() < 1e-4, "{}", out[27]);
        assert!((out[8 * 10 + 9] - 1.0).abs() < 1e-5 && out[2 * 10 + 8] == 0.0);
        // A diagonal band crossing the left border: visible area of the triangle x>=0.
        let out = render(&[&[[-4.0, 0.0], [4.0, 8.0], [-4.0, 8.0]]], 10, 10);
        assert!(
            (out.iter().sum::<f32>() - 8.0).abs() < 1e-3,
            "{}",
            out.iter().sum::<f32>()
        );
    }
}
