//! A small scanline polygon filler (non-zero winding, pixel-centre sampling), deterministic:
//! the original's hard-edged masks at full size, as layer bits or painter's layer indices.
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
}

impl Rasterizer {
    pub fn new() -> Rasterizer {
        Rasterizer::default()
    }

    /// Walks the polygon's scanlines: `sub` sample lines per pixel row at
    /// `y = row + (k + 0.5) / sub`, rows clipped to `0..rows`. For each row with coverage it
    /// calls `row_fn(row, spans)` with the covered x intervals of all its sample lines.
    fn scan(
        &mut self,
        pts: &[[f32; 2]],
        rows: usize,
        sub: usize,
        mut row_fn: impl FnMut(usize, &[(f32, f32)]),
    ) {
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
        // (NaN coordinates fail these comparisons and are skipped too.)
        if self.edges.is_empty()
            || ymax.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
            || ymin.partial_cmp(&(rows as f32)) != Some(std::cmp::Ordering::Less)
        {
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

    /// Painter's fill: writes `value` into every pixel whose centre lies in the polygon.
    pub fn fill_value(
        &mut self,
        pts: &[[f32; 2]],
        buf: &mut [u8],
        cols: usize,
        rows: usize,
        value: u8,
    ) {
        self.scan(pts, rows, 1, |row, spans| {
            let line = &mut buf[row * cols..(row + 1) * cols];
            for &(x0, x1) in spans {
                let c0 = (x0 - 0.5).ceil().clamp(0.0, cols as f32) as usize;
                let c1 = (x1 - 0.5).ceil().clamp(0.0, cols as f32) as usize;
                if c0 < c1 {
                    line[c0..c1].fill(value);
                }
            }
        });
    }

    /// Binary fill: sets (or, with `erase`, clears) `bit` in every pixel whose centre lies in
    /// the polygon. `buf` is `rows x cols`, row-major.
    pub fn fill_bits(
        &mut self,
        pts: &[[f32; 2]],
        buf: &mut [u16],
        cols: usize,
        rows: usize,
        bit: u16,
        erase: bool,
    ) {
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
        r.fill_bits(
            &[[2.0, 3.0], [7.0, 3.0], [7.0, 10.0], [2.0, 10.0]],
            &mut buf,
            20,
            20,
            1,
            false,
        );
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
        r.fill_bits(
            &[[-50.0, -50.0], [50.0, -50.0], [50.0, 50.0], [-50.0, 50.0]],
            &mut buf,
            10,
            10,
            1,
            false,
        );
        assert_eq!(count(&buf), 100);
    }
}
