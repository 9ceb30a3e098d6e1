//! Oriented boxes in the ground plane and their overlap test (separating axes).

/// An oriented rectangle: centre, unit axes (forward, right), half sizes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obb {
    pub cx: f64,
    pub cy: f64,
    /// cos / sin of the yaw.
    pub c: f64,
    pub s: f64,
    pub hx: f64,
    pub hy: f64,
}

impl Obb {
    pub fn new(cx: f64, cy: f64, yaw_deg: f64, hx: f64, hy: f64) -> Obb {
        let (s, c) = yaw_deg.to_radians().sin_cos();
        Obb {
            cx,
            cy,
            c,
            s,
            hx,
            hy,
        }
    }

    /// Radius of the circumscribed circle (broad phase).
    pub fn radius(&self) -> f64 {
        self.hx.hypot(self.hy)
    }

    /// The four corners, counter-clockwise in the (x forward, y right) sense.
    pub fn corners(&self) -> [[f64; 2]; 4] {
        let (fx, fy) = (self.c * self.hx, self.s * self.hx);
        let (rx, ry) = (-self.s * self.hy, self.c * self.hy);
        [
            [self.cx + fx + rx, self.cy + fy + ry],
            [self.cx + fx - rx, self.cy + fy - ry],
            [self.cx - fx - rx, self.cy - fy - ry],
            [self.cx - fx + rx, self.cy - fy + ry],
        ]
    }

    /// Separating-axis overlap test of two rectangles (4 axes).
    pub fn overlaps(&self, o: &Obb) -> bool {
        let (dx, dy) = (o.cx - self.cx, o.cy - self.cy);
        let rr = self.radius() + o.radius();
        if dx * dx + dy * dy > rr * rr {
            return false;
        }
        let axes = [(self.c, self.s), (-self.s, self.c), (o.c, o.s), (-o.s, o.c)];
        for (ax, ay) in axes {
            let dist = (dx * ax + dy * ay).abs();
            let ra = self.hx * (self.c * ax + self.s * ay).abs()
                + self.hy * (-self.s * ax + self.c * ay).abs();
            let rb = o.hx * (o.c * ax + o.s * ay).abs() + o.hy * (-o.s * ax + o.c * ay).abs();
            if dist > ra + rb {
                return false;
            }
        }
        true
    }

    /// Does the segment a-b come within `r` of this box? (Used for route corridors.)
    pub fn near_segment(&self, a: [f64; 2], b: [f64; 2], r: f64) -> bool {
        // Treat the segment as a thin box of half width r.
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        if len < 1e-9 {
            let seg = Obb {
                cx: a[0],
                cy: a[1],
                c: 1.0,
                s: 0.0,
                hx: r,
                hy: r,
            };
            return self.overlaps(&seg);
        }
        let seg = Obb {
            cx: 0.5 * (a[0] + b[0]),
            cy: 0.5 * (a[1] + b[1]),
            c: dx / len,
            s: dy / len,
            hx: 0.5 * len,
            hy: r,
        };
        self.overlaps(&seg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotated_boxes_overlap_only_when_they_touch() {
        let a = Obb::new(0.0, 0.0, 0.0, 2.0, 1.0);
        assert!(a.overlaps(&Obb::new(3.9, 0.0, 0.0, 2.0, 1.0)));
        assert!(!a.overlaps(&Obb::new(4.1, 0.0, 0.0, 2.0, 1.0)));
        // A 45° box whose corner points at a's side: its circle would overlap, the box not.
        let b = Obb::new(0.0, 2.5, 45.0, 1.0, 1.0);
        assert!(!a.overlaps(&b), "corner at y = 2.5 - 1.414 = 1.086 > 1");
        let b = Obb::new(0.0, 2.3, 45.0, 1.0, 1.0);
        assert!(a.overlaps(&b));
    }

    #[test]
    fn corners_are_at_half_sizes() {
        let a = Obb::new(1.0, 2.0, 90.0, 2.0, 1.0);
        // Facing +y: front corners at y = 4.
        for c in &a.corners()[..2] {
            assert!((c[1] - 4.0).abs() < 1e-9);
        }
    }
}
