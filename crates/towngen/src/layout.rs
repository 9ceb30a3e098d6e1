//! The town's plan before any OpenDRIVE: a jittered grid of junctions whose rows and columns are
//! corridors with one cross-section each, an outer ring road, a few removed interior edges
//! (T-junctions), and the control (signals or stop signs) of every junction. All random choices
//! come from one seeded ChaCha stream, drawn in a fixed order.

use crate::geom::s_curve;
use crate::profile::{Profile, PARKING_W};
use crate::spec::TownSpec;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Arm directions of a grid node, in the order used everywhere (E, N, W, S).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Dir {
    E = 0,
    N = 1,
    W = 2,
    S = 3,
}

pub(crate) const DIRS: [Dir; 4] = [Dir::E, Dir::N, Dir::W, Dir::S];

impl Dir {
    pub fn unit(self) -> (f64, f64) {
        match self {
            Dir::E => (1.0, 0.0),
            Dir::N => (0.0, 1.0),
            Dir::W => (-1.0, 0.0),
            Dir::S => (0.0, -1.0),
        }
    }
    pub fn angle(self) -> f64 {
        (self as u8) as f64 * std::f64::consts::FRAC_PI_2
    }
    pub fn opposite(self) -> Dir {
        DIRS[(self as usize + 2) % 4]
    }
    /// E/W arms belong to the node's row, N/S arms to its column.
    pub fn is_row(self) -> bool {
        matches!(self, Dir::E | Dir::W)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Control {
    /// Two arms at a ring corner: no junction, a curved road joins them.
    Corner,
    Signals,
    /// Stop signs on the arms whose bit (1 << Dir) is set.
    Stop(u8),
}

/// Straight part of every connecting road at both ends, where the crosswalks lie.
pub(crate) const JUNCTION_LEAD_M: f64 = 5.0;
/// Radius of the ring road's corners.
pub(crate) const CORNER_RADIUS_M: f64 = 36.0;
/// Fraction of a curved street taken by its two arcs.
pub(crate) const S_CURVE_FILL: f64 = 0.8;

pub(crate) struct Grid {
    pub nr: usize,
    pub nc: usize,
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub rows: Vec<Profile>,
    pub cols: Vec<Profile>,
    pub jx: Vec<f64>,
    pub jy: Vec<f64>,
    /// Edge (i,j)-(i,j+1), index i*(nc-1)+j.
    pub h_edge: Vec<bool>,
    /// Edge (i,j)-(i+1,j), index i*nc+j.
    pub v_edge: Vec<bool>,
    pub control: Vec<Control>,
    /// Whether the junction at a node paints crosswalks on its arms.
    pub crosswalks: Vec<bool>,
    /// Distance from a node to its mouths along E/W (row) and N/S (column) arms.
    pub arm_row: Vec<f64>,
    pub arm_col: Vec<f64>,
}

impl Grid {
    pub fn node(&self, i: usize, j: usize) -> usize {
        i * self.nc + j
    }

    pub fn pos(&self, n: usize) -> (f64, f64) {
        let (i, j) = (n / self.nc, n % self.nc);
        (self.xs[j] + self.jx[n], self.ys[i] + self.jy[n])
    }

    /// The street leaving node `n` towards `d`, if present.
    pub fn has_arm(&self, n: usize, d: Dir) -> bool {
        let (i, j) = (n / self.nc, n % self.nc);
        match d {
            Dir::E => j + 1 < self.nc && self.h_edge[i * (self.nc - 1) + j],
            Dir::W => j > 0 && self.h_edge[i * (self.nc - 1) + j - 1],
            Dir::N => i + 1 < self.nr && self.v_edge[i * self.nc + j],
            Dir::S => i > 0 && self.v_edge[(i - 1) * self.nc + j],
        }
    }

    pub fn arm_count(&self, n: usize) -> usize {
        DIRS.iter().filter(|&&d| self.has_arm(n, d)).count()
    }

    /// Cross-section of the street on arm `d` of node `n`.
    pub fn arm_profile(&self, n: usize, d: Dir) -> &Profile {
        if d.is_row() {
            &self.rows[n / self.nc]
        } else {
            &self.cols[n % self.nc]
        }
    }

    pub fn arm_distance(&self, n: usize, d: Dir) -> f64 {
        if d.is_row() {
            self.arm_row[n]
        } else {
            self.arm_col[n]
        }
    }

    /// World position of the mouth of arm `d` of node `n`.
    pub fn mouth(&self, n: usize, d: Dir) -> (f64, f64) {
        let (x, y) = self.pos(n);
        let (ux, uy) = d.unit();
        let r = self.arm_distance(n, d);
        (x + r * ux, y + r * uy)
    }
}

fn pick<T: Copy>(rng: &mut ChaCha8Rng, items: &[T]) -> T {
    items[rng.gen_range(0..items.len())]
}

fn ring_profile() -> Profile {
    Profile {
        lanes: 2,
        lane_w: 3.5,
        parking_w: 0.0,
        sidewalk_w: 3.0,
        speed_kmh: 60,
    }
}

/// A corridor's cross-section. Suburban corridors (beyond the downtown radius) park less and
/// drive faster.
fn draw_profile(rng: &mut ChaCha8Rng, suburb: bool) -> Profile {
    let u: f64 = rng.gen();
    let lanes = if u < 0.45 {
        1
    } else if u < 0.85 {
        2
    } else {
        3
    };
    let lane_w = if lanes == 3 {
        pick(rng, &[3.25, 3.5])
    } else {
        pick(rng, &[3.25, 3.5, 3.75])
    };
    let parking = lanes <= 2 && rng.gen_bool(if suburb { 0.15 } else { 0.4 });
    let sidewalk_w = pick(rng, &[2.5, 3.0, 4.0]);
    let speed_kmh = match (lanes, suburb) {
        (1, false) => pick(rng, &[30, 40]),
        (2, false) => pick(rng, &[40, 50]),
        (1, true) => pick(rng, &[40, 50]),
        _ => pick(rng, &[50, 60]),
    };
    Profile {
        lanes,
        lane_w,
        parking_w: if parking { PARKING_W } else { 0.0 },
        sidewalk_w,
        speed_kmh,
    }
}

/// Positions of parallel streets across [-size/2, size/2]: gaps drawn from the downtown range
/// near the centre, growing to the suburban range further out, rescaled to end exactly.
fn line_positions(rng: &mut ChaCha8Rng, spec: &TownSpec) -> Vec<f64> {
    let half = 0.5 * spec.size_m;
    let range_at = |c: f64| {
        let t = ((c.abs() - spec.downtown_radius_m) / spec.downtown_radius_m).clamp(0.0, 1.0);
        let lo = spec.downtown_block_m.0 + t * (spec.suburb_block_m.0 - spec.downtown_block_m.0);
        let hi = spec.downtown_block_m.1 + t * (spec.suburb_block_m.1 - spec.downtown_block_m.1);
        (lo, hi)
    };
    let mut gaps = Vec::new();
    let mut at = -half;
    loop {
        let (lo, hi) = range_at(at);
        let g = rng.gen_range(lo..=hi);
        if at + g > half {
            // Keep the last gap only if dropping it would stretch the others too much.
            if half - at > 0.5 * g || gaps.len() < 2 {
                gaps.push(g);
            }
            break;
        }
        gaps.push(g);
        at += g;
    }
    let scale = spec.size_m / gaps.iter().sum::<f64>();
    let mut xs = vec![-half];
    let mut acc = -half;
    for g in &gaps {
        acc += g * scale;
        xs.push(acc);
    }
    let last = xs.len() - 1;
    xs[last] = half;
    xs
}

/// Setback of a junction's mouths beyond the crossing street's sidewalk: room for the
/// crosswalk band and a right turn whose inner sidewalk edge keeps a radius of 1.5 m.
fn setback(row: &Profile, col: &Profile) -> f64 {
    JUNCTION_LEAD_M + 1.5 + (row.corner_stack() - col.corner_stack()).abs()
}

pub(crate) fn plan(spec: &TownSpec, rng: &mut ChaCha8Rng) -> Grid {
    let xs = line_positions(rng, spec);
    let ys = line_positions(rng, spec);
    let (nr, nc) = (ys.len(), xs.len());
    let mut rows = Vec::with_capacity(nr);
    let mut row_curved = Vec::with_capacity(nr);
    for (i, y) in ys.iter().enumerate() {
        let ring = i == 0 || i + 1 == nr;
        let suburb = y.abs() > spec.downtown_radius_m;
        rows.push(if ring {
            ring_profile()
        } else {
            draw_profile(rng, suburb)
        });
        row_curved.push(!ring && rng.gen_bool(0.45));
    }
    let mut cols = Vec::with_capacity(nc);
    let mut col_curved = Vec::with_capacity(nc);
    for (j, x) in xs.iter().enumerate() {
        let ring = j == 0 || j + 1 == nc;
        let suburb = x.abs() > spec.downtown_radius_m;
        cols.push(if ring {
            ring_profile()
        } else {
            draw_profile(rng, suburb)
        });
        col_curved.push(!ring && rng.gen_bool(0.45));
    }

    // Jitter: a curved column moves its nodes along x, a curved row along y; amplitude a
    // fraction of the neighbouring gaps so the S-curves stay gentle. Centimetre steps.
    let n_nodes = nr * nc;
    let mut jx = vec![0.0; n_nodes];
    let mut jy = vec![0.0; n_nodes];
    for i in 0..nr {
        for j in 0..nc {
            let n = i * nc + j;
            if col_curved[j] {
                let a = 0.08 * (xs[j] - xs[j - 1]).min(xs[j + 1] - xs[j]);
                jx[n] = (rng.gen_range(-a..=a) * 100.0).round() / 100.0;
            }
            if row_curved[i] {
                let a = 0.08 * (ys[i] - ys[i - 1]).min(ys[i + 1] - ys[i]);
                jy[n] = (rng.gen_range(-a..=a) * 100.0).round() / 100.0;
            }
        }
    }

    // Remove some interior edges (never one touching the ring, at most one per node), which
    // turns crossings into T-junctions. Every node keeps >= 3 arms, so no dead ends; and a grid
    // that loses at most one edge per node stays connected.
    let mut h_edge = vec![true; nr * (nc - 1)];
    let mut v_edge = vec![true; (nr - 1) * nc];
    let mut lost = vec![false; n_nodes];
    for i in 1..nr.saturating_sub(1) {
        for j in 1..nc.saturating_sub(2) {
            let (a, b) = (i * nc + j, i * nc + j + 1);
            if rng.gen_bool(0.12) && !lost[a] && !lost[b] {
                h_edge[i * (nc - 1) + j] = false;
                lost[a] = true;
                lost[b] = true;
            }
        }
    }
    for i in 1..nr.saturating_sub(2) {
        for j in 1..nc.saturating_sub(1) {
            let (a, b) = (i * nc + j, (i + 1) * nc + j);
            if rng.gen_bool(0.12) && !lost[a] && !lost[b] {
                v_edge[i * nc + j] = false;
                lost[a] = true;
                lost[b] = true;
            }
        }
    }

    let mut grid = Grid {
        nr,
        nc,
        xs,
        ys,
        rows,
        cols,
        jx,
        jy,
        h_edge,
        v_edge,
        control: vec![Control::Corner; n_nodes],
        crosswalks: vec![false; n_nodes],
        arm_row: vec![0.0; n_nodes],
        arm_col: vec![0.0; n_nodes],
    };

    for n in 0..n_nodes {
        let (i, j) = (n / nc, n % nc);
        let corner = (i == 0 || i + 1 == nr) && (j == 0 || j + 1 == nc);
        if corner {
            grid.arm_row[n] = CORNER_RADIUS_M;
            grid.arm_col[n] = CORNER_RADIUS_M;
            continue;
        }
        let (row, col) = (grid.rows[i], grid.cols[j]);
        let sb = setback(&row, &col);
        // E/W mouths clear the column street's sidewalk; N/S mouths the row street's.
        grid.arm_row[n] = col.half_width() + sb;
        grid.arm_col[n] = row.half_width() + sb;
        let suburb = grid.xs[j].abs().max(grid.ys[i].abs()) > spec.downtown_radius_m;
        grid.control[n] = draw_control(&mut *rng, &grid, n, suburb);
        // Signalised junctions always have crosswalks, half of the stop-sign ones do.
        grid.crosswalks[n] = grid.control[n] == Control::Signals || rng.gen_bool(0.5);
    }
    straighten_tight_streets(&mut grid);
    grid
}

fn draw_control(rng: &mut ChaCha8Rng, g: &Grid, n: usize, suburb: bool) -> Control {
    let (i, j) = (n / g.nc, n % g.nc);
    let (rl, cl) = (g.rows[i].lanes, g.cols[j].lanes);
    let p_signal = match (rl >= 2, cl >= 2) {
        (true, true) => 0.85,
        (true, false) | (false, true) => 0.55,
        (false, false) => 0.3,
    };
    let arms = g.arm_count(n);
    let p_signal = if arms == 3 { 0.8 * p_signal } else { p_signal };
    // Fewer lights out of town.
    let p_signal = if suburb { 0.6 * p_signal } else { p_signal };
    if rng.gen_bool(p_signal) {
        return Control::Signals;
    }
    let bit = |d: Dir| 1u8 << (d as u8);
    let mask = if arms == 3 {
        // The stem of a T stops; the through street has priority.
        let stem = DIRS
            .iter()
            .copied()
            .find(|&d| g.has_arm(n, d) && !g.has_arm(n, d.opposite()));
        stem.map_or(0, bit)
    } else if rl == cl {
        0b1111
    } else if rl < cl {
        bit(Dir::E) | bit(Dir::W)
    } else {
        bit(Dir::N) | bit(Dir::S)
    };
    Control::Stop(mask)
}

/// Forward and sideways distance between the mouths a street joins.
pub(crate) fn street_span(g: &Grid, a: usize, along_row: bool) -> (f64, f64) {
    let (d_start, d_end) = if along_row {
        (Dir::E, Dir::W)
    } else {
        (Dir::N, Dir::S)
    };
    let b = if along_row { a + 1 } else { a + g.nc };
    let (sx, sy) = g.mouth(a, d_start);
    let (ex, ey) = g.mouth(b, d_end);
    if along_row {
        (ex - sx, ey - sy)
    } else {
        (ey - sy, -(ex - sx))
    }
}

/// A street whose S-curve would be tighter than its own width allows gets its end nodes
/// unjittered; repeated until every street fits (jitter only ever goes to zero, so it ends).
fn straighten_tight_streets(g: &mut Grid) {
    loop {
        let mut changed = false;
        for n in 0..g.nr * g.nc {
            for (along_row, d) in [(true, Dir::E), (false, Dir::N)] {
                if !g.has_arm(n, d) {
                    continue;
                }
                let (du, dv) = street_span(g, n, along_row);
                let prof = if along_row {
                    g.rows[n / g.nc]
                } else {
                    g.cols[n % g.nc]
                };
                let (_, r) = s_curve(du, dv, S_CURVE_FILL);
                if du < 30.0 || r < prof.half_width() + 15.0 {
                    let b = if along_row { n + 1 } else { n + g.nc };
                    for m in [n, b] {
                        if g.jx[m] != 0.0 || g.jy[m] != 0.0 {
                            g.jx[m] = 0.0;
                            g.jy[m] = 0.0;
                            changed = true;
                        }
                    }
                }
            }
        }
        if !changed {
            return;
        }
    }
}
