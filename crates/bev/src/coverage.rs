//! Exact area-coverage rasterisation by signed-area accumulation: every polygon edge adds
//! the signed area it sweeps to an accumulation buffer; a running sum along each row then
//! gives each pixel's covered fraction. Cost is proportional to the edges' length in pixels,
//! with no per-scanline sorting, which is what makes the 224x224 network input cheap.
//!
//! Polygons are oriented consistently before accumulating, so the shapes of one layer add
//! up: abutting shapes (road chunks, neighbouring lanes) meet without seams, overlaps clamp
//! to full coverage.

/// Accumulation buffer for one layer at a time: `rows x (cols + 2)`.
pub struct CoverageAccumulator {
    cols: usize,
    rows: usize,
    stride: usize,
    acc: Vec<f32>,
    /// Touched cells per row: a bit per 16-column block.
    dirty: Vec<u64>,
    /// Touched rows r0..r1.
    r0: usize,
    r1: usize,
}

/// Columns per dirty-tracking block.
const BLOCK: usize = 16;

/// Bits of the blocks that hold columns lo..hi.
#[inline]
fn blocks(lo: usize, hi: usize) -> u64 {
    let (b0, b1) = (lo / BLOCK, (hi - 1) / BLOCK);
    (u64::MAX >> (63 - b1)) & (u64::MAX << b0)
}

/// floor for x >= 0 without a libm call (the baseline x86-64 target has no roundss).
#[inline]
fn floor_pos(x: f32) -> f32 {
    (x as u32) as f32
}

#[inline]
fn ceil_pos(x: f32) -> f32 {
    let f = floor_pos(x);
    if f < x {
        f + 1.0
    } else {
        f
    }
}

impl CoverageAccumulator {
    pub fn new(cols: usize, rows: usize) -> CoverageAccumulator {
        assert!(cols + 2 <= 64 * BLOCK, "at most {} columns", 64 * BLOCK - 2);
        let stride = cols + 2;
        CoverageAccumulator {
            cols,
            rows,
            stride,
            acc: vec![0.0; stride * rows],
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
        for i in 0..n {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            area2 += a[0] * b[1] - b[0] * a[1];
        }
        if area2 == 0.0 || !area2.is_finite() {
            return;
        }
        let sign = if area2 > 0.0 { 1.0 } else { -1.0 };
        for i in 0..n {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            self.add_edge_clipped(a, b, sign);
        }
    }

    /// Splits an edge at x = 0 and x = cols; outside parts run along the border, where
    /// their area still counts for the pixels inside.
    fn add_edge_clipped(&mut self, a: [f32; 2], b: [f32; 2], sign: f32) {
        let w = self.cols as f32;
        if a[0] >= 0.0 && a[0] <= w && b[0] >= 0.0 && b[0] <= w {
            self.add_line(a, b, sign); // the common case: inside
            return;
        }
        if (a[1] < 0.0 && b[1] < 0.0) || (a[1] >= self.rows as f32 && b[1] >= self.rows as f32) {
            return; // above or below the grid: no row to touch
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
            let p = [p[0].clamp(0.0, w), p[1]];
            let q = [q[0].clamp(0.0, w), q[1]];
            self.add_line(p, q, sign);
        }
    }

    /// One edge with x inside [0, cols]: per pixel row, the signed area it leaves to its
    /// right, spread over the cells it crosses.
    fn add_line(&mut self, p: [f32; 2], q: [f32; 2], sign: f32) {
        if p[1] == q[1] {
            return;
        }
        let (dir, p, q) = if p[1] < q[1] {
            (sign, p, q)
        } else {
            (-sign, q, p)
        };
        let dxdy = (q[0] - p[0]) / (q[1] - p[1]);
        let r0 = floor_pos(p[1].max(0.0)) as usize;
        let r1 = ceil_pos(q[1].clamp(0.0, self.rows as f32)) as usize;
        if r0 >= r1 {
            return;
        }
        self.r0 = self.r0.min(r0);
        self.r1 = self.r1.max(r1);
        let acc = &mut self.acc[..];
        let stride = self.stride;
        for (row, dirty) in self.dirty.iter_mut().enumerate().take(r1).skip(r0) {
            let ya = p[1].max(row as f32);
            let yb = q[1].min(row as f32 + 1.0);
            if yb <= ya {
                continue;
            }
            let d = (yb - ya) * dir;
            let xa = p[0] + (ya - p[1]) * dxdy;
            let xb = p[0] + (yb - p[1]) * dxdy;
            let (x0, x1) = if xa < xb { (xa, xb) } else { (xb, xa) };
            let base = row * stride;
            let x0i = floor_pos(x0);
            let x1c = ceil_pos(x1);
            let i0 = base + x0i as usize;
            if x1c <= x0i + 1.0 {
                // Within one cell: its share right of the mean x carries to the next cell.
                let xm = 0.5 * (x0 + x1) - x0i;
                acc[i0] += d * (1.0 - xm);
                acc[i0 + 1] += d * xm;
                *dirty |= blocks(i0 - base, i0 - base + 2);
            } else {
                let s = 1.0 / (x1 - x0);
                let f0 = x0 - x0i;
                let a0 = 0.5 * s * (1.0 - f0) * (1.0 - f0);
                let f1 = x1 - x1c + 1.0;
                let am = 0.5 * s * f1 * f1;
                let i1 = base + x1c as usize; // one past the last crossed cell
                acc[i0] += d * a0;
                if i1 == i0 + 2 {
                    acc[i0 + 1] += d * (1.0 - a0 - am);
                } else {
                    let a1 = s * (1.5 - f0);
                    acc[i0 + 1] += d * (a1 - a0);
                    for c in &mut acc[i0 + 2..i1 - 1] {
                        *c += d * s;
                    }
                    let a2 = a1 + (i1 - i0 - 3) as f32 * s;
                    acc[i1 - 1] += d * (1.0 - a2 - am);
                }
                acc[i1] += d * am;
                *dirty |= blocks(i0 - base, i1 - base + 1);
            }
        }
    }

    /// Resolves the layer: calls `f(index, coverages)` for runs of pixels of one row
    /// (index = row * cols + col of the run's first pixel; coverages in [0, 1], mostly > 0)
    /// and clears the buffer.
    pub fn drain(&mut self, mut f: impl FnMut(usize, &[f32])) {
        let mut run = [0f32; BLOCK];
        for row in self.r0..self.r1.min(self.rows) {
            let mut dirty = std::mem::take(&mut self.dirty[row]);
            if dirty == 0 {
                continue;
            }
            let base = row * self.stride;
            let out = row * self.cols;
            let mut sum = 0.0f32;
            let mut col = (dirty.trailing_zeros() as usize) * BLOCK;
            // Walk the row from the first dirty block: dirty blocks cell by cell, clean
            // blocks at the constant running sum (inside a shape) or skipped (outside).
            while dirty != 0 && col < self.cols {
                let b = col / BLOCK;
                let end = ((b + 1) * BLOCK).min(self.cols);
                if dirty & (1 << b) != 0 {
                    for (r, v) in run.iter_mut().zip(&mut self.acc[base + col..base + end]) {
                        sum += *v;
                        *v = 0.0;
                        *r = sum.abs().min(1.0);
                    }
                    f(out + col, &run[..end - col]);
                    dirty &= !(1 << b);
                } else {
                    let a = sum.abs().min(1.0);
                    if a > 1e-4 {
                        run.fill(a);
                        f(out + col, &run[..end - col]);
                    }
                }
                col = end;
            }
            // Contributions beyond the last column (edges clamped to the right border).
            for v in &mut self.acc[base + self.cols.min(col)..base + self.stride] {
                *v = 0.0;
            }
        }
        self.r0 = usize::MAX;
        self.r1 = 0;
    }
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
        acc.drain(|i, run| out[i..i + run.len()].copy_from_slice(run));
        assert!(acc.acc.iter().all(|&v| v == 0.0), "drain clears");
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
        // A diagonal band crossing the left border: visible area of the triangle x>=0.
        let out = render(&[&[[-4.0, 0.0], [4.0, 8.0], [-4.0, 8.0]]], 10, 10);
        assert!(
            (out.iter().sum::<f32>() - 8.0).abs() < 1e-3,
            "{}",
            out.iter().sum::<f32>()
        );
    }
}
