//! Reference-line geometry: poses, line/arc primitives, and the two curve shapes the town uses
//! (S-curves between junctions, line-arc-line turns inside junctions). OpenDRIVE frame: x east,
//! y north, heading counter-clockwise from +x, curvature positive to the left.

use std::f64::consts::FRAC_PI_2;

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pose {
    pub x: f64,
    pub y: f64,
    pub hdg: f64,
}

impl Pose {
    pub fn new(x: f64, y: f64, hdg: f64) -> Self {
        Pose { x, y, hdg }
    }

    /// The point `d` metres to the right of this pose (negative `d`: to the left).
    pub fn offset_right(&self, d: f64) -> Pose {
        Pose {
            x: self.x + d * self.hdg.sin(),
            y: self.y - d * self.hdg.cos(),
            hdg: self.hdg,
        }
    }

    /// `p` in this pose's frame: (forward, left).
    pub fn to_local(self, x: f64, y: f64) -> (f64, f64) {
        let (dx, dy) = (x - self.x, y - self.y);
        let (s, c) = self.hdg.sin_cos();
        (dx * c + dy * s, -dx * s + dy * c)
    }
}

/// One planView geometry record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Prim {
    Line { length: f64 },
    Arc { length: f64, curvature: f64 },
}

impl Prim {
    pub fn length(&self) -> f64 {
        match *self {
            Prim::Line { length } | Prim::Arc { length, .. } => length,
        }
    }

    pub fn curvature(&self) -> f64 {
        match *self {
            Prim::Line { .. } => 0.0,
            Prim::Arc { curvature, .. } => curvature,
        }
    }

    /// Pose at the end of this primitive when it starts at `p`.
    pub fn advance(&self, p: Pose) -> Pose {
        match *self {
            Prim::Line { length } => Pose {
                x: p.x + length * p.hdg.cos(),
                y: p.y + length * p.hdg.sin(),
                hdg: p.hdg,
            },
            Prim::Arc {
                length,
                curvature: k,
            } => {
                let h1 = p.hdg + k * length;
                Pose {
                    x: p.x + (h1.sin() - p.hdg.sin()) / k,
                    y: p.y + (p.hdg.cos() - h1.cos()) / k,
                    hdg: h1,
                }
            }
        }
    }
}

/// Pose at the end of a chain of primitives.
pub(crate) fn end_pose(start: Pose, prims: &[Prim]) -> Pose {
    prims.iter().fold(start, |p, g| g.advance(p))
}

pub(crate) fn total_length(prims: &[Prim]) -> f64 {
    prims.iter().map(Prim::length).sum()
}

/// Street between two junction mouths that face each other: a straight line, or (when the far
/// mouth is shifted sideways by `dv`) a tangent-continuous S-curve line-arc-arc-line whose two
/// arcs take the middle `fill` fraction of the forward distance `du`.
/// Returns the primitives and the arcs' radius (infinite for a line).
pub(crate) fn s_curve(du: f64, dv: f64, fill: f64) -> (Vec<Prim>, f64) {
    if dv.abs() < 1e-9 {
        return (vec![Prim::Line { length: du }], f64::INFINITY);
    }
    let span = fill * du;
    // Two equal arcs of radius r turning by theta then back: forward 2 r sin(theta), sideways
    // 2 r (1 - cos(theta)); their ratio fixes theta = 2 atan(|dv| / span).
    let theta = 2.0 * (dv.abs() / span).atan();
    let r = span / (2.0 * theta.sin());
    let k = dv.signum() / r;
    let lead = 0.5 * (du - span);
    let arc = r * theta;
    (
        vec![
            Prim::Line { length: lead },
            Prim::Arc {
                length: arc,
                curvature: k,
            },
            Prim::Arc {
                length: arc,
                curvature: -k,
            },
            Prim::Line { length: lead },
        ],
        r,
    )
}

/// Quarter turn inside a junction from a start pose to an end point at (`du` forward, `dv` left)
/// heading +-90 degrees: line, 90-degree arc, line, with at least `lead` metres of straight at
/// both ends (room for the crosswalks). Returns the primitives and the arc radius.
pub(crate) fn quarter_turn(du: f64, dv: f64, lead: f64) -> Option<(Vec<Prim>, f64)> {
    let r = du.min(dv.abs()) - lead;
    if r <= 1.0 {
        return None;
    }
    let mut prims = vec![Prim::Line { length: du - r }];
    prims.push(Prim::Arc {
        length: r * FRAC_PI_2,
        curvature: dv.signum() / r,
    });
    prims.push(Prim::Line {
        length: dv.abs() - r,
    });
    Some((prims, r))
}

/// Smallest signed angle from `a` to `b`, in (-pi, pi].
pub(crate) fn angle_diff(a: f64, b: f64) -> f64 {
    let mut d = (b - a) % std::f64::consts::TAU;
    if d > std::f64::consts::PI {
        d -= std::f64::consts::TAU;
    } else if d <= -std::f64::consts::PI {
        d += std::f64::consts::TAU;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Pose, b: Pose) -> bool {
        (a.x - b.x).abs() < 1e-9
            && (a.y - b.y).abs() < 1e-9
            && angle_diff(a.hdg, b.hdg).abs() < 1e-12
    }

    #[test]
    fn s_curve_reaches_the_shifted_mouth_with_the_same_heading() {
        let start = Pose::new(10.0, -3.0, 0.3);
        for dv in [-14.0, -0.5, 0.0, 2.0, 14.0] {
            let (prims, r) = s_curve(60.0, dv, 0.8);
            let end = end_pose(start, &prims);
            let (u, v) = start.to_local(end.x, end.y);
            assert!(
                (u - 60.0).abs() < 1e-9 && (v - dv).abs() < 1e-9,
                "dv {dv}: got ({u}, {v})"
            );
            assert!(angle_diff(end.hdg, start.hdg).abs() < 1e-12);
            assert!(r > 20.0);
        }
    }

    #[test]
    fn quarter_turns_close() {
        let start = Pose::new(0.0, 0.0, std::f64::consts::PI);
        for (du, dv) in [(20.0, 15.0), (15.0, -20.0), (12.0, 12.0)] {
            let (prims, _) = quarter_turn(du, dv, 4.0).unwrap();
            let end = end_pose(start, &prims);
            let (u, v) = start.to_local(end.x, end.y);
            assert!((u - du).abs() < 1e-9 && (v - dv).abs() < 1e-9);
            let want = Pose::new(end.x, end.y, start.hdg + dv.signum() * FRAC_PI_2);
            assert!(close(end, want));
            assert!(prims[0].length() >= 4.0 && prims[2].length() >= 4.0 - 1e-12);
        }
        assert!(quarter_turn(4.5, 10.0, 4.0).is_none());
    }

    #[test]
    fn offsets_and_local_frame() {
        let p = Pose::new(1.0, 2.0, FRAC_PI_2);
        let q = p.offset_right(3.0);
        assert!((q.x - 4.0).abs() < 1e-12 && (q.y - 2.0).abs() < 1e-12);
        let (u, v) = p.to_local(1.0, 5.0);
        assert!((u - 3.0).abs() < 1e-12 && v.abs() < 1e-12);
    }
}
