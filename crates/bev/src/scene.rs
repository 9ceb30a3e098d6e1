//! Per-frame shapes: every layer's polygons for one snapshot, in the target grid's pixel
//! coordinates, in draw order. Geometry is built in canvas pixels (the original's 10 px/m
//! image, where its line thicknesses and radii are defined) and then mapped to the grid.

use priboot_snapshot::{ActorClass, ActorState, TrafficLightState, WorldSnapshot};

use crate::config::Rules;
use crate::layers::Layer;
use crate::statics::StaticLayers;
use crate::view::View;

/// Actors this far above or below the ego are not drawn (LB2.0 parks actors underground).
pub const Z_FILTER_M: f64 = 25.0;
/// Route: the first 150 points of the dense route, a 30 px (3 m) polyline.
pub const ROUTE_POINTS: usize = 150;
const ROUTE_HALF_PX: f64 = 15.0;
/// Traffic-light disc radius, `int(10 * 1.2)` px.
const LIGHT_RADIUS_PX: f64 = 12.0;
/// `priboot` preset: a light is a 1 m band over each stop line it governs.
const LIGHT_BAND_HALF_PX: f64 = 5.0;
/// Arrows: 90 px at 120 km/h = 2.7 px per m/s.
const ARROW_PX_PER_MPS: f64 = 90.0 / (120.0 / 3.6);
/// The original zeroes velocities above this (its teleport filter), m/s.
const TELEPORT_MPS: f64 = 35.0;
/// Most sides of a disc polygon.
const DISC_SEGMENTS: usize = 32;

/// One polygon of the scene.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Shape {
    pub layer: Layer,
    /// Clears the layer instead of filling it (the original's hero fill with 0).
    pub erase: bool,
    pub start: u32,
    pub len: u32,
}

#[derive(Default)]
pub(crate) struct Scene {
    pub pts: Vec<[f32; 2]>,
    pub shapes: Vec<Shape>,
    /// Scratch: distances along a broken line's vertices.
    cum: Vec<f32>,
}

/// Which layer an actor class goes to under the rules (None: not drawn).
pub(crate) fn layer_of(class: ActorClass, rules: &Rules) -> Option<Layer> {
    match class {
        ActorClass::Vehicle => Some(Layer::Vehicles),
        ActorClass::EmergencyVehicle => Some(Layer::Emergency),
        ActorClass::Bicycle => Some(Layer::Bikes),
        ActorClass::Motorbike if rules.motorbikes_as_bikes => Some(Layer::Bikes),
        ActorClass::Motorbike => Some(Layer::Vehicles),
        ActorClass::Pedestrian => Some(Layer::Pedestrians),
        ActorClass::Construction => Some(Layer::Constructions),
        // LB2.0's parked-car meshes (static.prop.mesh) are not drawn by the original.
        ActorClass::StaticProp => None,
    }
}

impl Scene {
    pub fn clear(&mut self) {
        self.pts.clear();
        self.shapes.clear();
    }

    /// Closes the polygon started at `start`; drops it when it misses the grid.
    fn finish(&mut self, view: &View, layer: Layer, erase: bool, start: usize) {
        let pts = &self.pts[start..];
        let (cols, rows) = (view.grid.cols as f32, view.grid.rows as f32);
        let (mut x0, mut y0, mut x1, mut y1) = (
            f32::INFINITY,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NEG_INFINITY,
        );
        // Plain compares (one minss/maxss each; `f32::min` adds NaN handling): a NaN vertex
        // is skipped either way, and its polygon is dropped by the rasteriser.
        for p in pts {
            x0 = if p[0] < x0 { p[0] } else { x0 };
            x1 = if p[0] > x1 { p[0] } else { x1 };
            y0 = if p[1] < y0 { p[1] } else { y0 };
            y1 = if p[1] > y1 { p[1] } else { y1 };
        }
        if pts.len() < 3 || x1 <= 0.0 || y1 <= 0.0 || x0 >= cols || y0 >= rows {
            self.pts.truncate(start);
            return;
        }
        self.shapes.push(Shape {
            layer,
            erase,
            start: start as u32,
            len: (self.pts.len() - start) as u32,
        });
    }

    fn world_poly(
        &mut self,
        view: &View,
        layer: Layer,
        erase: bool,
        pts: impl Iterator<Item = (f64, f64)>,
    ) {
        let start = self.pts.len();
        self.pts.extend(pts.map(|(x, y)| view.world(x, y)));
        self.finish(view, layer, erase, start);
    }

    /// The actor's box from its transform (the bounding-box offset is ignored, as the
    /// original does), half sizes scaled by `scale` and at least `min_half`.
    fn actor_box(
        &mut self,
        view: &View,
        layer: Layer,
        erase: bool,
        a: &ActorState,
        scale: f64,
        min_half: f64,
    ) {
        let ex = (a.extent.x * scale).max(min_half);
        let ey = (a.extent.y * scale).max(min_half);
        let (s, c) = a.pose.yaw_deg.to_radians().sin_cos();
        let (x, y) = (a.pose.location.x, a.pose.location.y);
        let corners = [(ex, ey), (ex, -ey), (-ex, -ey), (-ex, ey)];
        self.world_poly(
            view,
            layer,
            erase,
            corners
                .iter()
                .map(|&(fx, fy)| (x + c * fx - s * fy, y + s * fx + c * fy)),
        );
    }

    fn disc(&mut self, view: &View, layer: Layer, u: f64, v: f64, r: f64) {
        let start = self.pts.len();
        // Enough sides that the polygon stays within 0.1 target px of the circle.
        let r_px = r * view.grid.sx.max(view.grid.sy);
        let sides = if r_px > 0.1 {
            (std::f64::consts::PI / (1.0 - 0.1 / r_px).acos()).ceil() as usize
        } else {
            4
        };
        let sides = sides.clamp(8, DISC_SEGMENTS);
        for i in 0..sides {
            let t = std::f64::consts::TAU * i as f64 / sides as f64;
            self.pts.push(view.canvas(u + r * t.cos(), v + r * t.sin()));
        }
        self.finish(view, layer, false, start);
    }

    /// A straight stroke in canvas pixels: half width `hw`, extended by `cap` at both ends.
    fn stroke(
        &mut self,
        view: &View,
        layer: Layer,
        a: (f64, f64),
        b: (f64, f64),
        hw: f64,
        cap: f64,
    ) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt();
        let (tx, ty) = if len > 1e-9 {
            (dx / len, dy / len)
        } else {
            (1.0, 0.0)
        };
        let (nx, ny) = (-ty * hw, tx * hw);
        let (a, b) = (
            (a.0 - tx * cap, a.1 - ty * cap),
            (b.0 + tx * cap, b.1 + ty * cap),
        );
        let start = self.pts.len();
        for (u, v) in [
            (a.0 + nx, a.1 + ny),
            (b.0 + nx, b.1 + ny),
            (b.0 - nx, b.1 - ny),
            (a.0 - nx, a.1 - ny),
        ] {
            self.pts.push(view.canvas(u, v));
        }
        self.finish(view, layer, false, start);
    }

    /// `cv2.arrowedLine` from the actor's location along its velocity: 2.7 px per m/s, tip
    /// lines at +-45 degrees of constant length.
    fn arrow(&mut self, view: &View, a: &ActorState, thick: f64, tip: f64, rules: &Rules) {
        let (mut vx, mut vy) = (a.velocity.x, a.velocity.y);
        let teleport = if rules.signed_teleport_filter {
            vx > TELEPORT_MPS || vy > TELEPORT_MPS
        } else {
            vx.abs() > TELEPORT_MPS || vy.abs() > TELEPORT_MPS
        };
        if teleport {
            (vx, vy) = (0.0, 0.0);
        }
        let s = view.world_to_canvas(a.pose.location.x, a.pose.location.y);
        let (du, dv) = view.world_dir_to_canvas(vx, vy);
        let e = (s.0 + ARROW_PX_PER_MPS * du, s.1 + ARROW_PX_PER_MPS * dv);
        let hw = 0.5 * thick;
        self.stroke(view, Layer::Arrows, s, e, hw, hw);
        let len = ((e.0 - s.0).powi(2) + (e.1 - s.1).powi(2)).sqrt();
        if len > 1e-6 {
            // The back direction turned by +-45 degrees.
            let (bx, by) = ((s.0 - e.0) / len, (s.1 - e.1) / len);
            let h = std::f64::consts::FRAC_1_SQRT_2;
            for sg in [1.0, -1.0] {
                let (dx, dy) = (h * (bx - sg * by), h * (sg * bx + by));
                self.stroke(
                    view,
                    Layer::Arrows,
                    e,
                    (e.0 + tip * dx, e.1 + tip * dy),
                    hw,
                    hw,
                );
            }
        }
    }

    /// The route polyline, 30 px thick with round joins and caps (as OpenCV's thick
    /// polyline). Collinear runs are merged and joins that turn less than 6 degrees get no
    /// disc (the wedge it would fill is < 0.03 px deep), which keeps a 150-point route to a
    /// few dozen shapes.
    fn route(&mut self, view: &View, snap: &WorldSnapshot) {
        let mut pts: Vec<(f64, f64)> = Vec::with_capacity(ROUTE_POINTS);
        for p in snap.route.iter().take(ROUTE_POINTS) {
            let q = view.world_to_canvas(p.x, p.y);
            if pts
                .last()
                .is_some_and(|l: &(f64, f64)| (l.0 - q.0).hypot(l.1 - q.1) < 1e-6)
            {
                continue;
            }
            pts.push(q);
        }
        let Some(&first) = pts.first() else { return };
        let heading = |a: (f64, f64), b: (f64, f64)| (b.1 - a.1).atan2(b.0 - a.0);
        let turn = |h0: f64, h1: f64| {
            let d = (h1 - h0).rem_euclid(std::f64::consts::TAU);
            d.min(std::f64::consts::TAU - d)
        };
        self.disc(view, Layer::Route, first.0, first.1, ROUTE_HALF_PX);
        let mut start = first;
        let mut i = 1;
        while i < pts.len() {
            // Extend the stroke while the points stay within 0.1 px of the chord.
            let mut j = i;
            while j + 1 < pts.len() {
                let (a, b) = (start, pts[j + 1]);
                let len = (b.0 - a.0).hypot(b.1 - a.1).max(1e-9);
                let off = |p: &(f64, f64)| {
                    ((p.0 - a.0) * (b.1 - a.1) - (p.1 - a.1) * (b.0 - a.0)).abs() / len
                };
                if pts[i..=j].iter().all(|p| off(p) <= 0.1) {
                    j += 1;
                } else {
                    break;
                }
            }
            let end = pts[j];
            self.stroke(view, Layer::Route, start, end, ROUTE_HALF_PX, 0.0);
            let last = j + 1 == pts.len();
            if last {
                self.disc(view, Layer::Route, end.0, end.1, ROUTE_HALF_PX);
            } else {
                let (h0, h1) = (heading(start, end), heading(end, pts[j + 1]));
                if turn(h0, h1) > 6f64.to_radians() {
                    self.disc(view, Layer::Route, end.0, end.1, ROUTE_HALF_PX);
                } else {
                    self.round_join(view, end, h0, h1);
                }
            }
            start = end;
            i = j + 1;
        }
    }

    /// Fills the wedge between two route strokes meeting at `c` with headings `h0`, `h1`
    /// (small turns): a fan through the mid normal approximates the round join within
    /// 0.01 px. Only on the outer side of the turn: the inner side's sector lies inside the
    /// first stroke (its points are behind `c` along `h0`, within the half width), so a fan
    /// there would change no pixel of the union.
    fn round_join(&mut self, view: &View, c: (f64, f64), h0: f64, h1: f64) {
        let mut dh = h1 - h0;
        while dh > std::f64::consts::PI {
            dh -= std::f64::consts::TAU;
        }
        while dh < -std::f64::consts::PI {
            dh += std::f64::consts::TAU;
        }
        if dh == 0.0 {
            return; // collinear: the strokes meet without a gap
        }
        let r = ROUTE_HALF_PX;
        // The gap opens at headings h0 - 90 deg .. h1 - 90 deg for dh > 0 (and mirrored).
        let side = if dh > 0.0 { -1.0 } else { 1.0 };
        let start = self.pts.len();
        self.pts.push(view.canvas(c.0, c.1));
        for t in [0.0, 0.5, 1.0] {
            let h = h0 + dh * t + side * std::f64::consts::FRAC_PI_2;
            self.pts
                .push(view.canvas(c.0 + r * h.cos(), c.1 + r * h.sin()));
        }
        self.finish(view, Layer::Route, false, start);
    }

    /// The dashes of one broken-line chunk: 0.95 m on, 2.05 m off, starting at distances
    /// `3k - phase` from the chunk start; each a 0.1 m wide quad on its chord (dashes are cut
    /// at the chunk ends; the neighbouring chunk draws the rest).
    fn dashes(&mut self, view: &View, line: &[[f32; 2]], phase: f32, ox: f32, oy: f32) {
        const DASH: f32 = 0.95;
        const PERIOD: f32 = 3.0;
        const HALF: f32 = 0.05;
        if line.len() < 2 {
            return;
        }
        // Distance along the line at each vertex (computed once; a chunk has <= 41).
        let mut cum = std::mem::take(&mut self.cum);
        cum.clear();
        cum.push(0.0f32);
        let mut total = 0.0f32;
        for w in line.windows(2) {
            let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
            total += (dx * dx + dy * dy).sqrt();
            cum.push(total);
        }
        let point = |seg: usize, d: f32| {
            let (a, b) = (line[seg], line[seg + 1]);
            let len = (cum[seg + 1] - cum[seg]).max(1e-6);
            let t = ((d - cum[seg]) / len).clamp(0.0, 1.0);
            [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
        };
        let last_seg = line.len() - 2;
        let mut seg = 0usize;
        let mut d0 = -phase;
        while d0 < total {
            let (s0, s1) = (d0.max(0.0), (d0 + DASH).min(total));
            d0 += PERIOD;
            if s1 <= s0 {
                continue;
            }
            // Advance to the segment holding s0, then find the one holding s1.
            while seg < last_seg && cum[seg + 1] < s0 {
                seg += 1;
            }
            let p0 = point(seg, s0);
            let mut seg1 = seg;
            while seg1 < last_seg && cum[seg1 + 1] < s1 {
                seg1 += 1;
            }
            let p1 = point(seg1, s1);
            let (dx, dy) = (p1[0] - p0[0], p1[1] - p0[1]);
            let len = (dx * dx + dy * dy).sqrt().max(1e-6);
            let (nx, ny) = (-dy / len * HALF, dx / len * HALF);
            let start = self.pts.len();
            for q in [
                [p0[0] + nx, p0[1] + ny],
                [p1[0] + nx, p1[1] + ny],
                [p1[0] - nx, p1[1] - ny],
                [p0[0] - nx, p0[1] - ny],
            ] {
                self.pts.push(view.rel(q[0] - ox, q[1] - oy));
            }
            self.finish(view, Layer::Lanes, false, start);
        }
        self.cum = cum;
    }

    /// Builds every layer of `snap` for `view`.
    pub fn build(
        &mut self,
        statics: &StaticLayers,
        snap: &WorldSnapshot,
        view: &View,
        rules: &Rules,
    ) {
        self.clear();
        let ego = &snap.ego;
        let ego_z = ego.pose.location.z;
        let near = |z: f64| (z - ego_z).abs() < Z_FILTER_M;
        let (ex, ey) = view.ego_xy();
        let (ox, oy) = (ex as f32, ey as f32);
        let static_poly = |scene: &mut Scene, layer: Layer, pts: &[[f32; 2]]| {
            let start = scene.pts.len();
            scene
                .pts
                .extend(pts.iter().map(|p| view.rel(p[0] - ox, p[1] - oy)));
            scene.finish(view, layer, false, start);
        };

        // 0 road, 1 route, 2 lane markings.
        let (lo, hi) = view.world_aabb(1.0);
        let (road, marks) = statics.query(lo, hi);
        for p in road {
            static_poly(self, Layer::Road, statics.poly(p));
        }
        self.route(view, snap);
        for p in marks {
            static_poly(self, Layer::Lanes, statics.poly(p));
        }
        for (line, phase) in statics.dashed_in(lo, hi) {
            self.dashes(view, line, phase, ox, oy);
        }

        // 3 vehicles, 4 emergency, 5 bikes.
        for layer in [Layer::Vehicles, Layer::Emergency, Layer::Bikes] {
            for a in &snap.actors {
                if layer_of(a.class, rules) == Some(layer) && near(a.pose.location.z) {
                    self.actor_box(view, layer, false, a, 1.0, 0.0);
                }
            }
            if layer == Layer::Vehicles && rules.erase_hero_from_vehicles {
                self.actor_box(view, layer, true, ego, 1.0, 0.0);
            }
        }
        // 6 ego (never height-filtered).
        self.actor_box(view, Layer::Ego, false, ego, 1.0, 0.0);

        // 7-9 lights by state.
        for (layer, state) in [
            (Layer::GreenLights, TrafficLightState::Green),
            (Layer::YellowLights, TrafficLightState::Yellow),
            (Layer::RedLights, TrafficLightState::Red),
        ] {
            for tl in snap.traffic_lights.iter().filter(|t| t.state == state) {
                if rules.z_filter_props_and_lights && !near(tl.pole.z) {
                    continue;
                }
                if rules.lights_on_stop_lines && !tl.stop_lines.is_empty() {
                    for [a, b] in &tl.stop_lines {
                        let a = view.world_to_canvas(a.x, a.y);
                        let b = view.world_to_canvas(b.x, b.y);
                        self.stroke(view, layer, a, b, LIGHT_BAND_HALF_PX, 0.0);
                    }
                } else {
                    let (u, v) = view.world_to_canvas(tl.pole.x, tl.pole.y);
                    self.disc(view, layer, u, v, LIGHT_RADIUS_PX);
                }
            }
        }

        // 10 pedestrians (enlarged in the original).
        for a in snap
            .actors
            .iter()
            .filter(|a| a.class == ActorClass::Pedestrian)
        {
            if near(a.pose.location.z) {
                self.actor_box(
                    view,
                    Layer::Pedestrians,
                    false,
                    a,
                    rules.pedestrian_scale,
                    rules.pedestrian_min_half_m,
                );
            }
        }
        // 11 the active stop-sign area.
        if let Some(zone) = &snap.stop_zone {
            self.world_poly(
                view,
                Layer::Stops,
                false,
                zone.polygon.iter().map(|p| (p.x, p.y)),
            );
        }
        // 12 construction props (not height-filtered in the original).
        for a in snap
            .actors
            .iter()
            .filter(|a| a.class == ActorClass::Construction)
        {
            if !rules.z_filter_props_and_lights || near(a.pose.location.z) {
                self.actor_box(view, Layer::Constructions, false, a, 1.0, 0.0);
            }
        }
        // 13 motion arrows: the ego, then vehicles, bikes, emergency vehicles, pedestrians.
        self.arrow(view, ego, 2.0, 5.0, rules);
        for layer in [
            Layer::Vehicles,
            Layer::Bikes,
            Layer::Emergency,
            Layer::Pedestrians,
        ] {
            let (thick, tip) = if matches!(layer, Layer::Bikes | Layer::Pedestrians) {
                (1.0, 3.0)
            } else {
                (2.0, 5.0)
            };
            for a in &snap.actors {
                if layer_of(a.class, rules) == Some(layer) && near(a.pose.location.z) {
                    self.arrow(view, a, thick, tip, rules);
                }
            }
        }
        debug_assert!(self.shapes.windows(2).all(|w| w[0].layer <= w[1].layer));
    }
}
