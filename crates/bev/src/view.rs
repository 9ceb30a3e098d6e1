//! The BEV's geometry: world -> "canvas" (the original 1000x800 image's continuous pixel
//! coordinates) -> target grid (the full image itself, or the network's 224x224 crop of the
//! 256x256 area resize).
//!
//! Canvas coordinates: u to the right (columns), v down (rows); pixel (row r, col c) covers
//! [c, c+1) x [r, r+1), so the ego's location sits at the centre of pixel (700, 400).

/// Original resolution, pixels per metre.
pub const PX_PER_M: f64 = 10.0;
/// Full BEV size (rows x cols).
pub const FULL_ROWS: usize = 1000;
pub const FULL_COLS: usize = 800;
/// Ego pixel in the full BEV.
pub const EGO_ROW: usize = 700;
pub const EGO_COL: usize = 400;
/// The network's input: area resize to 256x256, then a centre crop of 224x224.
pub const RESIZED: usize = 256;
pub const NET: usize = 224;
pub const NET_CROP_OFFSET: usize = (RESIZED - NET) / 2;

/// An axis-aligned map from canvas to a target grid: `X = sx*u + ox`, `Y = sy*v + oy`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub cols: usize,
    pub rows: usize,
    pub sx: f64,
    pub ox: f64,
    pub sy: f64,
    pub oy: f64,
}

impl Grid {
    /// The full 1000x800 image.
    pub const fn full() -> Grid {
        Grid {
            cols: FULL_COLS,
            rows: FULL_ROWS,
            sx: 1.0,
            ox: 0.0,
            sy: 1.0,
            oy: 0.0,
        }
    }

    /// The network's 224x224 crop of the 256x256 resize: 3.2 px/m across, 2.56 px/m along.
    pub fn network() -> Grid {
        let sx = RESIZED as f64 / FULL_COLS as f64;
        let sy = RESIZED as f64 / FULL_ROWS as f64;
        Grid {
            cols: NET,
            rows: NET,
            sx,
            ox: -(NET_CROP_OFFSET as f64),
            sy,
            oy: -(NET_CROP_OFFSET as f64),
        }
    }

    /// The canvas rectangle this grid shows: (u0, v0, u1, v1).
    pub fn canvas_extent(&self) -> (f64, f64, f64, f64) {
        (
            -self.ox / self.sx,
            -self.oy / self.sy,
            (self.cols as f64 - self.ox) / self.sx,
            (self.rows as f64 - self.oy) / self.sy,
        )
    }
}

/// World (CARLA frame, metres) -> target grid, for one ego pose.
#[derive(Clone, Copy, Debug)]
pub struct View {
    pub grid: Grid,
    ego_x: f64,
    ego_y: f64,
    cos: f64,
    sin: f64,
    /// world -> target, affine, relative to the ego: X = a*dx + b*dy + c, Y = d*dx + e*dy + f.
    m: [f32; 6],
}

impl View {
    pub fn new(grid: Grid, ego_x: f64, ego_y: f64, ego_yaw_deg: f64) -> View {
        let (sin, cos) = ego_yaw_deg.to_radians().sin_cos();
        // Ego frame: x_e = c*dx + s*dy (forward), y_e = -s*dx + c*dy (right).
        // Canvas: u = EGO_COL + 0.5 + 10*y_e, v = EGO_ROW + 0.5 - 10*x_e.
        let (u0, v0) = (EGO_COL as f64 + 0.5, EGO_ROW as f64 + 0.5);
        let k = PX_PER_M;
        let m = [
            (grid.sx * k * -sin) as f32,
            (grid.sx * k * cos) as f32,
            (grid.sx * u0 + grid.ox) as f32,
            (grid.sy * -k * cos) as f32,
            (grid.sy * -k * sin) as f32,
            (grid.sy * v0 + grid.oy) as f32,
        ];
        View {
            grid,
            ego_x,
            ego_y,
            cos,
            sin,
            m,
        }
    }

    /// World point -> target grid.
    #[inline]
    pub fn world(&self, x: f64, y: f64) -> [f32; 2] {
        let (dx, dy) = ((x - self.ego_x) as f32, (y - self.ego_y) as f32);
        self.rel(dx, dy)
    }

    /// World point relative to the map origin offset `(ox, oy)` given in f32 (static geometry).
    #[inline]
    pub fn rel(&self, dx: f32, dy: f32) -> [f32; 2] {
        let m = &self.m;
        [m[0] * dx + m[1] * dy + m[2], m[3] * dx + m[4] * dy + m[5]]
    }

    /// Canvas point -> target grid.
    #[inline]
    pub fn canvas(&self, u: f64, v: f64) -> [f32; 2] {
        [
            (self.grid.sx * u + self.grid.ox) as f32,
            (self.grid.sy * v + self.grid.oy) as f32,
        ]
    }

    /// World point -> canvas (full-image pixels).
    #[inline]
    pub fn world_to_canvas(&self, x: f64, y: f64) -> (f64, f64) {
        let (dx, dy) = (x - self.ego_x, y - self.ego_y);
        let xe = self.cos * dx + self.sin * dy;
        let ye = -self.sin * dx + self.cos * dy;
        (
            EGO_COL as f64 + 0.5 + PX_PER_M * ye,
            EGO_ROW as f64 + 0.5 - PX_PER_M * xe,
        )
    }

    /// A world-frame vector (e.g. a velocity) -> canvas pixel delta per unit.
    #[inline]
    pub fn world_dir_to_canvas(&self, vx: f64, vy: f64) -> (f64, f64) {
        let xe = self.cos * vx + self.sin * vy;
        let ye = -self.sin * vx + self.cos * vy;
        (ye, -xe)
    }

    /// Axis-aligned world box that contains everything this view shows, plus `margin_m`.
    pub fn world_aabb(&self, margin_m: f64) -> ([f64; 2], [f64; 2]) {
        let (u0, v0, u1, v1) = self.grid.canvas_extent();
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for (u, v) in [(u0, v0), (u1, v0), (u0, v1), (u1, v1)] {
            let ye = (u - EGO_COL as f64 - 0.5) / PX_PER_M;
            let xe = (EGO_ROW as f64 + 0.5 - v) / PX_PER_M;
            let x = self.ego_x + self.cos * xe - self.sin * ye;
            let y = self.ego_y + self.sin * xe + self.cos * ye;
            lo = [lo[0].min(x), lo[1].min(y)];
            hi = [hi[0].max(x), hi[1].max(y)];
        }
        (
            [lo[0] - margin_m, lo[1] - margin_m],
            [hi[0] + margin_m, hi[1] + margin_m],
        )
    }

    pub fn ego_xy(&self) -> (f64, f64) {
        (self.ego_x, self.ego_y)
    }
}
