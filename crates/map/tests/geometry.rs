//! Reference-line primitives against closed-form answers, and through a tiny map (the
//! CARLA towns use only lines and arcs).

use priboot_map::geometry::RefPoint;
use priboot_map::model::{Geometry, GeometryKind, ParamRange};
use priboot_map::Map;

fn geom(kind: GeometryKind, length: f64) -> Geometry {
    Geometry {
        s: 0.0,
        x: 10.0,
        y: -5.0,
        hdg: 0.7,
        length,
        kind,
    }
}

/// Local (u, v, heading) to world, for the start pose of `geom`.
fn world(u: f64, v: f64, h: f64) -> RefPoint {
    let (s, c) = 0.7f64.sin_cos();
    RefPoint {
        x: 10.0 + u * c - v * s,
        y: -5.0 + u * s + v * c,
        hdg: 0.7 + h,
    }
}

fn close(a: RefPoint, b: RefPoint, tol: f64) {
    let d = (a.x - b.x).hypot(a.y - b.y);
    assert!(d < tol, "position {a:?} vs {b:?} ({d})");
    assert!((a.hdg - b.hdg).abs() < tol, "heading {a:?} vs {b:?}");
}

#[test]
fn line() {
    let g = geom(GeometryKind::Line, 20.0);
    close(g.eval(7.5), world(7.5, 0.0, 0.0), 1e-12);
    // Clamped to the primitive.
    close(g.eval(25.0), world(20.0, 0.0, 0.0), 1e-12);
}

#[test]
fn arc() {
    for k in [0.05, -0.2] {
        let g = geom(GeometryKind::Arc { curvature: k }, 30.0);
        for ds in [0.0, 3.3, 30.0] {
            let a = k * ds;
            close(g.eval(ds), world(a.sin() / k, (1.0 - a.cos()) / k, a), 1e-9);
        }
    }
}

/// Fresnel-type integrals of cos/sin(a u^2) from 0 to s, by their power series.
fn fresnel(a: f64, s: f64) -> (f64, f64) {
    let (mut cx, mut sx) = (0.0, 0.0);
    let mut fact = 1.0; // n!
    for n in 0..40u32 {
        if n > 0 {
            fact *= n as f64;
        }
        let term = a.powi(n as i32) * s.powi(2 * n as i32 + 1) / (fact * (2 * n + 1) as f64);
        match n % 4 {
            0 => cx += term,
            1 => sx += term,
            2 => cx -= term,
            _ => sx -= term,
        }
    }
    (cx, sx)
}

#[test]
fn spiral_from_zero_curvature() {
    // Curvature 0 -> k1 over L: heading c s^2 / 2 with c = k1 / L.
    let (k1, len) = (0.08, 40.0);
    let g = geom(
        GeometryKind::Spiral {
            curv_start: 0.0,
            curv_end: k1,
        },
        len,
    );
    let c = k1 / len;
    for ds in [5.0, 20.0, 40.0] {
        let (u, v) = fresnel(c / 2.0, ds);
        close(g.eval(ds), world(u, v, c * ds * ds / 2.0), 1e-9);
    }
}

#[test]
fn spiral_with_constant_curvature_is_an_arc() {
    let k = 0.1;
    let g = geom(
        GeometryKind::Spiral {
            curv_start: k,
            curv_end: k,
        },
        25.0,
    );
    let a = k * 25.0;
    close(
        g.eval(25.0),
        world(a.sin() / k, (1.0 - a.cos()) / k, a),
        1e-9,
    );
}

/// Arc length of v = c u^2 from 0 to u.
fn parabola_len(c: f64, u: f64) -> f64 {
    let q = (1.0 + 4.0 * c * c * u * u).sqrt();
    u * q / 2.0 + (2.0 * c * u).asinh() / (4.0 * c)
}

#[test]
fn poly3_parabola() {
    let c = 0.02;
    let u_end = 30.0;
    let len = parabola_len(c, u_end);
    let g = geom(
        GeometryKind::Poly3 {
            a: 0.0,
            b: 0.0,
            c,
            d: 0.0,
        },
        len,
    );
    for u in [4.0, 17.0, 30.0] {
        let p = g.eval(parabola_len(c, u));
        close(p, world(u, c * u * u, (2.0 * c * u).atan()), 1e-7);
    }
}

#[test]
fn poly3_offset_line() {
    // v = 1.5 + 0.25 u: a straight line, lateral start offset 1.5.
    let len = 20.0;
    let g = geom(
        GeometryKind::Poly3 {
            a: 1.5,
            b: 0.25,
            c: 0.0,
            d: 0.0,
        },
        len,
    );
    let th = 0.25f64.atan();
    close(
        g.eval(8.0),
        world(8.0 * th.cos(), 1.5 + 8.0 * th.sin(), th),
        1e-9,
    );
}

#[test]
fn param_poly3_normalized_and_arc_length() {
    let (c, u_end) = (0.02, 30.0);
    let len = parabola_len(c, u_end);
    // Normalized: p in [0, 1], u = U p, v = c U^2 p^2.
    let norm = geom(
        GeometryKind::ParamPoly3 {
            u: [0.0, u_end, 0.0, 0.0],
            v: [0.0, 0.0, c * u_end * u_end, 0.0],
            range: ParamRange::Normalized,
        },
        len,
    );
    // arcLength: p in [0, length], same curve.
    let k = u_end / len;
    let arc = geom(
        GeometryKind::ParamPoly3 {
            u: [0.0, k, 0.0, 0.0],
            v: [0.0, 0.0, c * k * k, 0.0],
            range: ParamRange::ArcLength,
        },
        len,
    );
    for u in [2.0, 15.0, 30.0] {
        let want = world(u, c * u * u, (2.0 * c * u).atan());
        close(norm.eval(parabola_len(c, u)), want, 1e-7);
        close(arc.eval(parabola_len(c, u)), want, 1e-7);
    }
}

/// A one-road map with a spiral then a paramPoly3, lane -1 3.5 m wide: waypoints sit
/// 1.75 m right of the reference line, in CARLA's frame.
#[test]
fn waypoints_on_spiral_and_param_poly3_road() {
    let xodr = r#"<OpenDRIVE><header/>
      <road id="3" length="50" junction="-1">
        <planView>
          <geometry s="0" x="0" y="0" hdg="0" length="30"><spiral curvStart="0" curvEnd="0.05"/></geometry>
          <geometry s="30" x="0" y="0" hdg="0" length="20"><paramPoly3 aU="0" bU="20" cU="0" dU="0" aV="0" bV="0" cV="0" dV="0" pRange="normalized"/></geometry>
        </planView>
        <lanes><laneSection s="0">
          <center><lane id="0" type="none"/></center>
          <right><lane id="-1" type="driving"><width sOffset="0" a="3.5" b="0" c="0" d="0"/></lane></right>
        </laneSection></lanes>
      </road></OpenDRIVE>"#;
    let m = Map::from_xodr_str("spiral.xodr", xodr).unwrap();
    let c = 0.05 / 30.0;
    let s = 12.0;
    let (u, v) = fresnel(c / 2.0, s);
    let h = c * s * s / 2.0;
    let w = m.waypoint_xodr(3, -1, s).unwrap();
    let (x, y) = (u + 1.75 * h.sin(), v - 1.75 * h.cos());
    let l = w.transform.location;
    assert!(
        (l.x - x).abs() < 1e-6 && (l.y + y).abs() < 1e-6,
        "{l:?} vs ({x}, {})",
        -y
    );
    assert!((w.transform.rotation.yaw + h.to_degrees()).abs() < 1e-6);
    // On the paramPoly3 (a line along x from the origin here): s = 30 + 5.
    let w = m.waypoint_xodr(3, -1, 35.0).unwrap();
    let l = w.transform.location;
    assert!(
        (l.x - 5.0).abs() < 1e-6 && (l.y - 1.75).abs() < 1e-6,
        "{l:?}"
    );
    // next() walks along the lane by s.
    let n = m.next(&m.waypoint_xodr(3, -1, 10.0).unwrap(), 5.0);
    assert_eq!(n.len(), 1);
    assert!((n[0].s - 15.0).abs() < 1e-9);
    // And the nearest-lane query finds the lane from 1 m off its centre.
    let q = priboot_map::Location::new(5.0, 1.75 + 1.0, 0.0);
    let g = m
        .get_waypoint(q, true, priboot_map::LaneType::DRIVING)
        .unwrap();
    assert_eq!((g.road_id, g.lane_id), (3, -1));
    assert!((g.s - 35.0).abs() < 0.05, "{}", g.s);
}
