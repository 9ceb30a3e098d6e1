//! A small scanline polygon filler (non-zero winding), deterministic, with two outputs:
//! binary pixel-centre sampling (the original's hard-edged masks) and area coverage from
//! sub-scanlines with exact horizontal coverage (anti-aliased rendering at the network size).
//!
//! tiny-skia would do the job but pays per-shape setup and RGBA blending we don't need; a
//! BEV is thousands of tiny convex-ish shapes written as layer bits or coverage.

/// One polygon edge, top to bottom: x at y is `x0 + (y - y0) * dxdy`.
#[derive(Clone, Copy, Debug)]
struct Edge {
    y0: f32,
    y1: f32,
    x0: f32,
    dxdy: f32,
    dir: i8,
}

/// Reusable scratch for filling polygons.
#[derive(Default)]
pub struct Rasterizer {
    edges: Vec<Edge>,
    active: Vec<u32>,
    xs: Vec<(f32, i8)>,
    spans: Vec<(f32, f32)>,
    acc: Vec<f32>,
}

impl Rasterizer {
    pub fn new() -> Rasterizer {
        Rasterizer::default()
    }

    /// Walks the polygon's scanlines: `sub` sample lines per pixel row at
    /// `y = row + (k + 0.5) / sub`, rows clipped to `0..rows`. For each row with coverage it
    /// calls `row_fn(row, spans)` with the covered x intervals of all its sample lines.
    fn scan(&mut self, pts: &[[f32; 2]], rows: usize, sub: usize, mut row_fn: impl FnMut(usize, &[(f32, f32)])) {
        let n = pts.len();
        if n < 3 {
            return;
        }
        self.edges.clear();
        let (mut ymin, mut ymax) = (f32::INFINITY, f32::NEG_INFINITY);
        for i in 0..n {
            let a = pts[i];
            let b = pts[if i + 1 == n { 0 } else { i + 1 }];
            if !(a[1] != b[1]) {
                continue; // horizontal (or NaN): no crossings
            }
            let (top, bot, dir) = if a[1] < b[1] { (a, b, 1) } else { (b, a, -1) };
            ymin = ymin.min(top[1]);
            ymax = ymax.max(bot[1]);
            self.edges.push(Edge {
                y0: top[1],
                y1: bot[1],
                x0: top[0],
                dxdy: (bot[0] - top[0]) / (bot[1] - top[1]),
                dir,
            });
        }
        if self.edges.is_empty() || !(ymax > 0.0) || !(ymin < rows as f32) {
            return;
        }
        self.edges.sort_unstable_by(|a, b| a.y0.total_cmp(&b.y0));
        let subf = sub as f32;
        // First and one-past-last sample line index: (j + 0.5) / sub in [ymin, ymax).
        let j0 = ((ymin * subf - 0.5).ceil().max(0.0)) as usize;
        let j1 = (((ymax * subf - 0.5).ceil()).min((rows * sub) as f32)).max(0.0) as usize;
        self.active.clear();
        self.spans.clear();
        let mut next = 0usize;
        let mut cur_row = usize::MAX;
        for j in j0..j1 {
            let row = j / sub;
            if row != cur_row {
                if !self.spans.is_empty() {
                    row_fn(cur_row, &self.spans);
                    self.spans.clear();
                }
                cur_row = row;
            }
            let y = (j as f32 + 0.5) / subf;
            while next < self.edges.len() && self.edges[next].y0 <= y {
                self.active.push(next as u32);
                next += 1;
            }
            let edges = &self.edges;
            self.active.retain(|&e| edges[e as usize].y1 > y);
            self.xs.clear();
            for &e in &self.active {
                let e = &edges[e as usize];
                self.xs.push((e.x0 + (y - e.y0) * e.dxdy, e.dir));
            }
            if self.xs.len() < 2 {
                continue;
            }
            self.xs.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            let mut wind = 0i32;
            let mut start = 0.0f32;
            for &(x, d) in &self.xs {
                let was = wind;
                wind += d as i32;
                if was == 0 && wind != 0 {
                    start = x;
                } else if was != 0 && wind == 0 && x > start {
                    self.spans.push((start, x));
                }
            }
        }
        if !self.spans.is_empty() {
            row_fn(cur_row, &self.spans);
            self.spans.clear();
        }
    }

    /// Binary fill: sets (or, with `erase`, clears) `bit` in every pixel whose centre lies in
    /// the polygon. `buf` is `rows x cols`, row-major.
    pub fn fill_bits(&mut self, pts: &[[f32; 2]], buf: &mut [u16], cols: usize, rows: usize, bit: u16, erase: bool) {
        self.scan(pts, rows, 1, |row, spans| {
            let line = &mut buf[row * cols..(row + 1) * cols];
            for &(x0, x1) in spans {
                // Pixel c is inside when its centre c + 0.5 is in [x0, x1).
                let c0 = (x0 - 0.5).ceil().clamp(0.0, cols as f32) as usize;
                let c1 = (x1 - 0.5).ceil().clamp(0.0, cols as f32) as usize;
                if c0 >= c1 {
                    continue;
                }
                if erase {
                    line[c0..c1].iter_mut().for_each(|p| *p &= !bit);
                } else {
                    line[c0..c1].iter_mut().for_each(|p| *p |= bit);
                }
            }
        });
    }

    /// Coverage fill: the polygon's area coverage of each pixel (from `sub` sample lines per
    /// row, exact along x) is merged into `cov` by `max`, so shapes of one layer that overlap
    /// form their union without exceeding 1. Returns the touched bounding box
    /// (c0, r0, c1, r1), empty when c0 >= c1.
    pub fn fill_coverage(&mut self, pts: &[[f32; 2]], cov: &mut [f32], cols: usize, rows: usize, sub: usize) -> (usize, usize, usize, usize) {
        let mut acc = std::mem::take(&mut self.acc);
        if acc.len() < cols + 1 {
            acc.resize(cols + 1, 0.0);
        }
        let w = 1.0 / sub as f32;
        let colsf = cols as f32;
        let mut bbox = (usize::MAX, usize::MAX, 0usize, 0usize);
        self.scan(pts, rows, sub, |row, spans| {
            let (mut lo, mut hi) = (usize::MAX, 0usize);
            for &(x0, x1) in spans {
                let x0 = x0.clamp(0.0, colsf);
                let x1 = x1.clamp(0.0, colsf);
                if x1 <= x0 {
                    continue;
                }
                let i0 = x0 as usize;
                let i1 = (x1 as usize).min(cols);
                lo = lo.min(i0);
                if i0 == i1 {
                    acc[i0] += (x1 - x0) * w;
                    hi = hi.max(i0 + 1);
                } else {
                    acc[i0] += (i0 as f32 + 1.0 - x0) * w;
                    for a in &mut acc[i0 + 1..i1] {
                        *a += w;
                    }
                    if i1 < cols {
                        acc[i1] += (x1 - i1 as f32) * w;
                        hi = hi.max(i1 + 1);
                    } else {
                        hi = hi.max(i1);
                    }
                }
            }
            if lo >= hi {
                return;
            }
            let line = &mut cov[row * cols + lo..row * cols + hi];
            for (c, a) in line.iter_mut().zip(acc[lo..hi].iter_mut()) {
                if *a > *c {
                    *c = *a;
                }
                *a = 0.0;
            }
            bbox.0 = bbox.0.min(lo);
            bbox.2 = bbox.2.max(hi);
            bbox.1 = bbox.1.min(row);
            bbox.3 = bbox.3.max(row + 1);
        });
        self.acc = acc;
        if bbox.0 == usize::MAX {
            (0, 0, 0, 0)
        } else {
            bbox
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(buf: &[u16]) -> usize {
        buf.iter().filter(|&&p| p != 0).count()
    }

    #[test]
    fn axis_aligned_square_covers_exactly_its_pixels() {
        let mut r = Rasterizer::new();
        let mut buf = vec![0u16; 20 * 20];
        r.fill_bits(&[[2.0, 3.0], [7.0, 3.0], [7.0, 10.0], [2.0, 10.0]], &mut buf, 20, 20, 1, false);
        assert_eq!(count(&buf), 5 * 7);
        assert_eq!(buf[3 * 20 + 2], 1);
        assert_eq!(buf[9 * 20 + 6], 1);
        assert_eq!(buf[10 * 20 + 6], 0);
        assert_eq!(buf[3 * 20 + 7], 0);
    }

    #[test]
    fn winding_order_does_not_matter_and_erase_clears() {
        let mut r = Rasterizer::new();
        let mut buf = vec![0u16; 20 * 20];
        let cw = [[2.0, 3.0], [7.0, 3.0], [7.0, 10.0], [2.0, 10.0]];
        let mut ccw = cw;
        ccw.reverse();
        r.fill_bits(&ccw, &mut buf, 20, 20, 2, false);
        assert_eq!(count(&buf), 35);
        r.fill_bits(&cw, &mut buf, 20, 20, 2, true);
        assert_eq!(count(&buf), 0);
    }

    #[test]
    fn clipping_outside_is_safe() {
        let mut r = Rasterizer::new();
        let mut buf = vec![0u16; 10 * 10];
        r.fill_bits(&[[-50.0, -50.0], [50.0, -50.0], [50.0, 50.0], [-50.0, 50.0]], &mut buf, 10, 10, 1, false);
        assert_eq!(count(&buf), 100);
        let mut cov = vec![0f32; 100];
        r.fill_coverage(&[[-5.0, -5.0], [50.0, -5.0], [50.0, 50.0]], &mut cov, 10, 10, 4);
        assert!(cov.iter().all(|&c| (0.0..=1.0001).contains(&c)));
    }

    #[test]
    fn coverage_is_area() {
        let mut r = Rasterizer::new();
        let mut cov = vec![0f32; 10 * 10];
        // Half-pixel offsets: x from 1.25 to 3.5, y from 2.0 to 4.0.
        r.fill_coverage(&[[1.25, 2.0], [3.5, 2.0], [3.5, 4.0], [1.25, 4.0]], &mut cov, 10, 10, 4);
        let total: f32 = cov.iter().sum();
        assert!((total - 2.25 * 2.0).abs() < 1e-4, "{total}");
        assert!((cov[2 * 10 + 1] - 0.75).abs() < 1e-5);
        assert!((cov[2 * 10 + 3] - 0.5).abs() < 1e-5);
        assert!((cov[2 * 10 + 2] - 1.0).abs() < 1e-5);
        // A triangle's total coverage approximates its area.
        let mut cov = vec![0f32; 10 * 10];
        r.fill_coverage(&[[0.0, 0.0], [8.0, 0.0], [0.0, 8.0]], &mut cov, 10, 10, 4);
        let total: f32 = cov.iter().sum();
        assert!((total - 32.0).abs() < 0.1, "{total}");
    }

    #[test]
    fn overlapping_shapes_of_a_layer_merge_without_exceeding_one() {
        let mut r = Rasterizer::new();
        let mut cov = vec![0f32; 10 * 10];
        let sq = [[1.0, 1.0], [5.0, 1.0], [5.0, 5.0], [1.0, 5.0]];
        r.fill_coverage(&sq, &mut cov, 10, 10, 4);
        r.fill_coverage(&sq, &mut cov, 10, 10, 4);
        assert!((cov.iter().sum::<f32>() - 16.0).abs() < 1e-4);
    }
}
