//! Reference-line evaluation: position and heading at a distance along one plan-view
//! primitive (line, arc, clothoid spiral, poly3, paramPoly3), OpenDRIVE frame.

use crate::model::{Geometry, GeometryKind, ParamRange};

/// A point on the reference line: OpenDRIVE x, y and heading (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefPoint {
    pub x: f64,
    pub y: f64,
    pub hdg: f64,
}

// 8-point Gauss-Legendre on [-1, 1]: exact for polynomials up to degree 15, which makes the
// Fresnel-type and arc-length integrals below accurate to ~1e-12 m on short sub-intervals.
const GL_X: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_W: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// Integral of `f` over [a, b], `n` equal sub-intervals of 8-point Gauss-Legendre.
fn integrate(a: f64, b: f64, n: usize, mut f: impl FnMut(f64) -> (f64, f64)) -> (f64, f64) {
    let h = (b - a) / n as f64;
    let (mut sx, mut sy) = (0.0, 0.0);
    for i in 0..n {
        let mid = a + h * (i as f64 + 0.5);
        let half = 0.5 * h;
        for k in 0..4 {
            for sign in [-1.0, 1.0] {
                let (fx, fy) = f(mid + sign * half * GL_X[k]);
                sx += GL_W[k] * half * fx;
                sy += GL_W[k] * half * fy;
            }
        }
    }
    (sx, sy)
}

fn cubic(c: &[f64; 4], p: f64) -> f64 {
    c[0] + p * (c[1] + p * (c[2] + p * c[3]))
}

fn cubic_d(c: &[f64; 4], p: f64) -> f64 {
    c[1] + p * (2.0 * c[2] + p * 3.0 * c[3])
}

/// Local (u, v) polynomial curve with parameter p; gives p where the arc length is `ds`.
fn param_at_arc_length(u: &[f64; 4], v: &[f64; 4], ds: f64, p_max: f64, len: f64) -> f64 {
    let speed = |p: f64| cubic_d(u, p).hypot(cubic_d(v, p));
    let arc = |p: f64| {
        let n = 1 + (p.abs() / (p_max.abs().max(1e-9)) * len / 5.0) as usize;
        integrate(0.0, p, n, |q| (speed(q), 0.0)).0
    };
    // Newton from the proportional guess; the speed is positive on a valid primitive.
    let mut p = if len > 0.0 { ds / len * p_max } else { 0.0 };
    for _ in 0..30 {
        let err = arc(p) - ds;
        let sp = speed(p).max(1e-9);
        let step = err / sp;
        p -= step;
        if step.abs() < 1e-13 * p_max.abs().max(1.0) {
            break;
        }
    }
    p
}

impl Geometry {
    /// Point at distance `ds` from this primitive's start (clamped to [0, length]).
    pub fn eval(&self, ds: f64) -> RefPoint {
        let ds = ds.clamp(0.0, self.length.max(0.0));
        let (sh, ch) = self.hdg.sin_cos();
        // Local frame: u along the start heading, v to its left.
        let local = |u: f64, v: f64, h: f64| RefPoint {
            x: self.x + u * ch - v * sh,
            y: self.y + u * sh + v * ch,
            hdg: self.hdg + h,
        };
        match &self.kind {
            GeometryKind::Line => local(ds, 0.0, 0.0),
            GeometryKind::Arc { curvature: k } => {
                let k = *k;
                if k.abs() < 1e-15 {
                    return local(ds, 0.0, 0.0);
                }
                let a = k * ds;
                local(a.sin() / k, (1.0 - a.cos()) / k, a)
            }
            GeometryKind::Spiral {
                curv_start: k0,
                curv_end: k1,
            } => {
                let c = if self.length > 0.0 {
                    (k1 - k0) / self.length
                } else {
                    0.0
                };
                let theta = |s: f64| k0 * s + 0.5 * c * s * s;
                // Sub-intervals keep the turned angle per interval below ~0.5 rad.
                let turn = (k0.abs().max(k1.abs())) * ds;
                let n = 1 + (turn / 0.5) as usize + (ds / 50.0) as usize;
                let (u, v) = integrate(0.0, ds, n, |s| {
                    let t = theta(s);
                    (t.cos(), t.sin())
                });
                local(u, v, theta(ds))
            }
            GeometryKind::Poly3 { a, b, c, d } => {
                let uc = [0.0, 1.0, 0.0, 0.0];
                let vc = [*a, *b, *c, *d];
                // u runs at most up to the arc length; use it as the parameter scale.
                let u = param_at_arc_length(&uc, &vc, ds, self.length, self.length);
                let v = cubic(&vc, u);
                local(u, v, cubic_d(&vc, u).atan())
            }
            GeometryKind::ParamPoly3 { u, v, range } => {
                let p_max = match range {
                    ParamRange::ArcLength => self.length,
                    ParamRange::Normalized => 1.0,
                };
                let p = param_at_arc_length(u, v, ds, p_max, self.length);
                let (uu, vv) = (cubic(u, p), cubic(v, p));
                let h = cubic_d(v, p).atan2(cubic_d(u, p));
                local(uu, vv, h)
            }
        }
    }

    /// True for primitives whose heading does not change.
    pub fn is_line(&self) -> bool {
        matches!(self.kind, GeometryKind::Line)
    }
}
