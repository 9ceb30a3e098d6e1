//! Known scenes render the right colour at the right pixel.

mod common;

use common::*;
use priboot_bev::{BevConfig, BevRenderer, Layer, Palette, Preset};
use priboot_snapshot::{ActorClass, Pose, StopZone, TrafficLightSnapshot, TrafficLightState, Vec3};

fn faithful(map: &priboot_map::Map) -> BevRenderer {
    BevRenderer::new(map, BevConfig::new(Preset::Faithful))
}

const F: Palette = Palette::faithful();

#[test]
fn ego_box_sits_at_row_700_col_400() {
    let map = straight_road("broken");
    let mut bev = faithful(&map);
    for yaw in [0.0, 37.0, 90.0, -135.0] {
        let snap = snapshot(10.0, 1.75, yaw);
        let img = bev.render_rgb(&snap);
        assert_eq!((img.width, img.height), (800, 1000));
        assert!(
            bev.render_masks(&snap).get(Layer::Ego, 700, 400),
            "yaw {yaw}"
        );
        // The centre itself carries the standing ego's arrow dot (2 px), as in the original.
        assert_eq!(img.pixel(700, 400), F.color(Layer::Arrows), "yaw {yaw}");
        assert_eq!(img.pixel(700, 403), F.color(Layer::Ego), "yaw {yaw}");
        // Ego half sizes 2.45 x 1.05 m: 24 px ahead still ego, 26 px ahead not.
        assert_eq!(img.pixel(700 - 23, 400), F.color(Layer::Ego), "yaw {yaw}");
        assert_ne!(img.pixel(700 - 26, 400), F.color(Layer::Ego), "yaw {yaw}");
        assert_eq!(img.pixel(700, 400 + 9), F.color(Layer::Ego), "yaw {yaw}");
        assert_ne!(img.pixel(700, 400 + 12), F.color(Layer::Ego), "yaw {yaw}");
    }
}

#[test]
fn actor_10m_ahead_5m_right_lands_at_row_600_col_450() {
    let map = straight_road("broken");
    let mut bev = faithful(&map);
    for yaw in [0.0, 30.0, 180.0, 271.0] {
        let mut snap = snapshot(0.0, 1.75, yaw);
        let car = actor_at(
            &snap,
            1,
            ActorClass::Vehicle,
            "vehicle.audi.tt",
            10.0,
            5.0,
            (0.5, 0.5),
        );
        snap.actors.push(car);
        let img = bev.render_rgb(&snap);
        assert_eq!(
            img.pixel(600, 450),
            F.color(Layer::Arrows),
            "yaw {yaw}: arrow dot at the centre"
        );
        assert_eq!(img.pixel(600, 453), F.color(Layer::Vehicles), "yaw {yaw}");
        assert_eq!(img.pixel(597, 450), F.color(Layer::Vehicles), "yaw {yaw}");
        // 0.5 m half size: 5 px each side and no more.
        for (dr, dc) in [(-7i32, 0i32), (7, 0), (0, -7), (0, 7)] {
            let p = img.pixel((600 + dr) as usize, (450 + dc) as usize);
            assert_ne!(p, F.color(Layer::Vehicles), "yaw {yaw} ({dr},{dc})");
        }
        let masks = bev.render_masks(&snap);
        assert!(masks.get(Layer::Vehicles, 600, 450));
        assert!(!masks.get(Layer::Vehicles, 600, 457));
    }
}

#[test]
fn road_and_markings_follow_the_map() {
    // Ego on lane -1 (CARLA y = +1.75, heading +x): the centre line is 1.75 m to the left,
    // the right edge 1.75 m to the right.
    let map = straight_road("solid");
    let mut bev = faithful(&map);
    let snap = snapshot(0.0, 1.75, 0.0);
    let img = bev.render_rgb(&snap);
    let road = F.color(Layer::Road);
    let white = F.color(Layer::Lanes);
    assert_eq!(img.pixel(300, 400), road);
    assert_eq!(
        img.pixel(300, 400 - 18),
        white,
        "centre line 17.5 px left of the ego's centre"
    );
    assert_eq!(img.pixel(300, 400 + 17), white, "edge line 17.5 px right");
    assert_eq!(img.pixel(300, 400 - 10), road);
    // Road covers both lanes plus the 0.25 m outline: 3.5 + 1.75 + 0.25 m left of the ego.
    assert_eq!(img.pixel(300, 400 - 50), road);
    assert_eq!(img.pixel(300, 400 - 55), road);
    assert_eq!(img.pixel(300, 400 - 56), [0, 0, 0]);
    assert_eq!(img.pixel(300, 400 + 19), road);
    assert_eq!(img.pixel(300, 400 + 22), [0, 0, 0]);
}

#[test]
fn broken_lines_are_one_metre_dashes_every_three_metres() {
    let map = straight_road("broken");
    let mut bev = faithful(&map);
    let snap = snapshot(0.0, 1.75, 0.0);
    let masks = bev.render_masks(&snap);
    let col = 400 - 18;
    let on: Vec<bool> = (0..1000).map(|r| masks.get(Layer::Lanes, r, col)).collect();
    let lit = on.iter().filter(|&&b| b).count();
    // 100 m of view, a third lit (the right lane's and the left lane's dashes coincide here
    // because both start at the road's ends 400 m apart, a multiple of 3 m away... or not).
    assert!(lit > 250 && lit < 700, "lit {lit}");
    // Runs of lit pixels are about 1 m (10 px) long.
    let mut runs = Vec::new();
    let mut n = 0;
    for &b in &on {
        if b {
            n += 1;
        } else if n > 0 {
            runs.push(n);
            n = 0;
        }
    }
    assert!(
        runs.iter().filter(|&&r| (8..=11).contains(&r)).count() >= 10,
        "{runs:?}"
    );
}

#[test]
fn red_light_shows_red_at_the_pole_and_on_its_stop_line() {
    let map = straight_road("broken");
    let mut snap = snapshot(0.0, 1.75, 0.0);
    let light = |state| TrafficLightSnapshot {
        id: 7,
        pole: Vec3::new(20.0, 6.75, 0.0),
        state,
        stop_lines: vec![[Vec3::new(15.0, 0.0, 0.0), Vec3::new(15.0, 3.5, 0.0)]],
    };
    snap.traffic_lights.push(light(TrafficLightState::Red));
    let mut bev = faithful(&map);
    let img = bev.render_rgb(&snap);
    // Pole 20 m ahead, 5 m right: row 500, col 450, a 1.2 m disc.
    assert_eq!(img.pixel(500, 450), F.color(Layer::RedLights));
    assert_eq!(img.pixel(500 + 11, 450), F.color(Layer::RedLights));
    assert_ne!(img.pixel(500 + 14, 450), F.color(Layer::RedLights));
    assert_ne!(
        img.pixel(550, 400),
        F.color(Layer::RedLights),
        "faithful: nothing on the stop line"
    );
    // Ours: on the stop line (15 m ahead, across the ego's lane), not at the pole.
    let mut ours = BevRenderer::new(&map, BevConfig::new(Preset::Priboot));
    let img = ours.render_rgb(&snap);
    let p = Palette::priboot();
    assert_eq!(img.pixel(550, 400), p.color(Layer::RedLights));
    assert_ne!(img.pixel(500, 450), p.color(Layer::RedLights));
    // Green and off lights.
    snap.traffic_lights[0] = light(TrafficLightState::Green);
    assert_eq!(
        bev.render_rgb(&snap).pixel(500, 450),
        F.color(Layer::GreenLights)
    );
    snap.traffic_lights[0] = light(TrafficLightState::Off);
    assert_eq!(bev.render_rgb(&snap).pixel(500, 450), [0, 0, 0]);
}

#[test]
fn draw_order_is_layer_order() {
    let map = straight_road("broken");
    let mut bev = faithful(&map);
    let mut snap = snapshot(0.0, 1.75, 0.0);
    // A pedestrian (layer 10) on top of a vehicle (3), 20 m ahead: violet wins.
    snap.actors.push(actor_at(
        &snap,
        1,
        ActorClass::Vehicle,
        "vehicle.audi.tt",
        20.0,
        0.0,
        (2.0, 1.5),
    ));
    snap.actors.push(actor_at(
        &snap,
        2,
        ActorClass::Pedestrian,
        "walker.pedestrian.0001",
        20.0,
        0.0,
        (0.2, 0.2),
    ));
    // A cone (12) on the route (1) 40 m ahead; a stop area (11) under it.
    snap.route = (0..60).map(|i| Vec3::new(i as f64, 1.75, 0.0)).collect();
    snap.actors.push(actor_at(
        &snap,
        3,
        ActorClass::Construction,
        "static.prop.constructioncone",
        40.0,
        0.0,
        (0.3, 0.3),
    ));
    snap.stop_zone = Some(StopZone {
        stop_id: 1,
        polygon: [(38.0, -0.25), (42.0, -0.25), (42.0, 3.75), (38.0, 3.75)]
            .iter()
            .map(|&(x, y)| Vec3::new(x, y, 0.0))
            .collect(),
    });
    let img = bev.render_rgb(&snap);
    assert_eq!(img.pixel(500, 400 + 3), F.color(Layer::Pedestrians));
    // Pedestrians are enlarged 5x in the faithful preset: 1 m half size.
    assert_eq!(img.pixel(500, 400 + 8), F.color(Layer::Pedestrians));
    assert_eq!(img.pixel(500, 400 + 12), F.color(Layer::Vehicles));
    assert_eq!(
        img.pixel(300, 400),
        F.color(Layer::Constructions),
        "props have no arrow"
    );
    assert_eq!(img.pixel(300, 400 + 10), F.color(Layer::Stops));
    assert_eq!(img.pixel(300 - 30, 400), F.color(Layer::Route));
    // The route lies under the markings and over the road.
    let masks = bev.render_masks(&snap);
    assert!(masks.get(Layer::Road, 300, 400) && masks.get(Layer::Route, 300, 400));
    // The arrow (13) is drawn over the ego for a moving ego.
    snap.ego.velocity = Vec3::new(10.0, 0.0, 0.0); // 27 px long, forward = up
    let img = bev.render_rgb(&snap);
    assert_eq!(img.pixel(700 - 10, 400), F.color(Layer::Arrows));
    assert_eq!(img.pixel(700 - 10, 400 + 6), F.color(Layer::Ego));
}

#[test]
fn height_filter_and_preset_quirks() {
    let map = straight_road("broken");
    let mut snap = snapshot(0.0, 1.75, 0.0);
    let mut sunk = actor_at(
        &snap,
        1,
        ActorClass::Vehicle,
        "vehicle.audi.tt",
        10.0,
        0.0,
        (1.0, 1.0),
    );
    sunk.pose.location.z = -200.0;
    snap.actors.push(sunk);
    let mut cone = actor_at(
        &snap,
        2,
        ActorClass::Construction,
        "static.prop.constructioncone",
        20.0,
        0.0,
        (0.5, 0.5),
    );
    cone.pose.location.z = -200.0;
    snap.actors.push(cone);
    snap.actors.push(actor_at(
        &snap,
        3,
        ActorClass::Motorbike,
        "vehicle.kawasaki.ninja",
        30.0,
        0.0,
        (1.0, 0.4),
    ));
    snap.actors.push(actor_at(
        &snap,
        4,
        ActorClass::Bicycle,
        "vehicle.bh.crossbike",
        40.0,
        0.0,
        (1.0, 0.4),
    ));
    let mut bev = faithful(&map);
    let m = bev.render_masks(&snap);
    assert!(
        !m.get(Layer::Vehicles, 600, 400),
        "underground vehicle is filtered"
    );
    assert!(
        m.get(Layer::Constructions, 500, 400),
        "faithful: underground props are drawn"
    );
    assert!(
        m.get(Layer::Vehicles, 400, 400),
        "faithful: motorbikes are vehicles"
    );
    assert!(m.get(Layer::Bikes, 300, 400));
    assert_eq!(bev.render_rgb(&snap).pixel(300, 403), F.color(Layer::Bikes));
    let mut ours = BevRenderer::new(&map, BevConfig::new(Preset::Priboot));
    let m = ours.render_masks(&snap);
    assert!(
        !m.get(Layer::Constructions, 500, 400),
        "priboot: underground props are filtered"
    );
    assert!(
        m.get(Layer::Bikes, 400, 400) && !m.get(Layer::Vehicles, 400, 400),
        "priboot: motorbikes are bikes"
    );
    assert_eq!(
        ours.render_rgb(&snap).pixel(300, 403),
        Palette::priboot().color(Layer::Bikes)
    );
}

#[test]
fn hero_is_erased_from_the_vehicle_mask_only_in_the_faithful_preset() {
    let map = straight_road("broken");
    let mut snap = snapshot(0.0, 1.75, 0.0);
    // A vehicle overlapping the ego's front.
    snap.actors.push(actor_at(
        &snap,
        1,
        ActorClass::Vehicle,
        "vehicle.audi.tt",
        3.0,
        0.0,
        (2.0, 1.0),
    ));
    let mut bev = faithful(&map);
    let m = bev.render_masks(&snap);
    assert!(!m.get(Layer::Vehicles, 700 - 15, 400));
    assert!(m.get(Layer::Vehicles, 700 - 40, 400));
    assert!(m.get(Layer::Ego, 700 - 15, 400));
    let mut ours = BevRenderer::new(&map, BevConfig::new(Preset::Priboot));
    assert!(ours.render_masks(&snap).get(Layer::Vehicles, 700 - 15, 400));
}

#[test]
fn rendering_is_deterministic() {
    let map = straight_road("broken");
    let mut snap = snapshot(3.0, 1.75, 12.5);
    snap.actors.push(actor(
        1,
        ActorClass::Vehicle,
        "vehicle.audi.tt",
        Pose::flat(20.0, -1.75, 180.0),
        (2.2, 1.0),
        (-5.0, 0.0),
    ));
    let mut a = faithful(&map);
    let mut b = faithful(&map);
    assert_eq!(a.render_rgb(&snap), b.render_rgb(&snap));
    assert_eq!(a.render_network_input(&snap), b.render_network_input(&snap));
    assert_eq!(a.render_rgb(&snap), a.render_rgb(&snap));
}

#[test]
fn static_layers_are_culled_to_the_view() {
    let map = straight_road("broken");
    let mut bev = faithful(&map);
    // 300 m beside the road: nothing but the ego (and its arrow dot).
    let snap = snapshot(0.0, 300.0, 0.0);
    let m = bev.render_masks(&snap);
    assert!(m
        .bits
        .iter()
        .all(|&b| b & (Layer::Road.bit() | Layer::Lanes.bit()) == 0));
    // 50 m from it, facing it: the road (7 m + outlines, 3.75 m each side of its centre
    // line) runs across the image at row 200.
    let snap = snapshot(0.0, 50.0, -90.0);
    let m = bev.render_masks(&snap);
    assert!(m.get(Layer::Road, 200 + 30, 400) && m.get(Layer::Road, 200 - 30, 10));
    assert!(!m.get(Layer::Road, 200 + 45, 400) && !m.get(Layer::Road, 200 - 45, 400));
}

#[test]
fn direct_network_input_approximates_the_resize_path() {
    let map = straight_road("broken");
    let mut bev = faithful(&map);
    let mut snap = snapshot(0.0, 1.75, 20.0);
    snap.route = (0..100).map(|i| Vec3::new(i as f64, 1.75, 0.0)).collect();
    for k in 0..6 {
        snap.actors.push(actor_at(
            &snap,
            10 + k,
            ActorClass::Vehicle,
            "vehicle.audi.tt",
            8.0 * k as f64 - 10.0,
            -3.5,
            (2.2, 1.0),
        ));
    }
    let direct = bev.render_network_input(&snap);
    let resized = bev.render_network_input_via_resize(&snap);
    assert_eq!(direct.len(), 3 * 224 * 224);
    let mad = direct
        .iter()
        .zip(&resized)
        .map(|(a, b)| (a - b).abs())
        .sum::<f32>()
        / direct.len() as f32;
    // Normalised units (1/255 of a colour level is ~0.017): well under one level on average.
    assert!(mad < 0.01, "mean abs diff {mad}");
    // The ego sits at (163.2, 112.2) of the crop: its mask channel is full there.
    let masks = bev.render_mask_tensor(&snap);
    let n = 224 * 224;
    assert!((masks[Layer::Ego.index() * n + 163 * 224 + 112] - 1.0).abs() < 1e-5);
    assert_eq!(masks[Layer::Ego.index() * n + 100 * 224 + 112], 0.0);
    // Black background normalises to -mean/std.
    assert!((direct[0] - (-0.485 / 0.229)).abs() < 1e-5);
}

/// The route is OpenCV's thick polyline: every pixel whose centre lies within 15 px of the
/// polyline is route, through gentle and sharp bends either way (joins without gaps), and
/// none farther than that.
#[test]
fn route_covers_exactly_its_15px_neighbourhood_through_bends() {
    let map = straight_road("broken");
    let mut bev = faithful(&map);
    let mut snap = snapshot(0.0, 1.75, 0.0);
    let (mut x, mut y, mut h) = (0.0f64, 1.75f64, 0.0f64);
    snap.route.push(Vec3::new(x, y, 0.0));
    for i in 0..75 {
        h += match i {
            8..=20 => 3.0f64, // gentle left: round joins
            26..=40 => -4.0,  // gentle right
            50 => 25.0,       // sharp: discs
            60 => -30.0,
            _ => 0.0,
        }
        .to_radians();
        x += 0.8 * h.cos();
        y += 0.8 * h.sin();
        snap.route.push(Vec3::new(x, y, 0.0));
    }
    let masks = bev.render_masks(&snap);
    // Route points in canvas pixels (yaw 0: forward is up, CARLA +y is right).
    let pts: Vec<(f64, f64)> = snap
        .route
        .iter()
        .map(|p| (400.5 + 10.0 * (p.y - 1.75), 700.5 - 10.0 * p.x))
        .collect();
    let dist = |u: f64, v: f64| {
        pts.windows(2)
            .map(|w| {
                let ((ax, ay), (bx, by)) = (w[0], w[1]);
                let (dx, dy) = (bx - ax, by - ay);
                let t = (((u - ax) * dx + (v - ay) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
                (u - ax - t * dx).hypot(v - ay - t * dy)
            })
            .fold(f64::MAX, f64::min)
    };
    // Pixels around the route only (the distance test is slow in debug builds).
    let (u0, u1) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.0), a.1.max(p.0)));
    let (v0, v1) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.1), a.1.max(p.1)));
    let cols = (u0 - 20.0).max(0.0) as usize..(u1 + 20.0).min(800.0) as usize;
    let rows = (v0 - 20.0).max(0.0) as usize..(v1 + 20.0).min(1000.0) as usize;
    let (mut inside, mut outside) = (0, 0);
    for row in rows {
        for col in cols.clone() {
            let d = dist(col as f64 + 0.5, row as f64 + 0.5);
            if d <= 14.7 {
                assert!(
                    masks.get(Layer::Route, row, col),
                    "gap at ({row}, {col}), {d:.2} px"
                );
                inside += 1;
            } else if d >= 15.3 {
                assert!(
                    !masks.get(Layer::Route, row, col),
                    "spill at ({row}, {col})"
                );
                outside += 1;
            }
        }
    }
    assert!(inside > 15_000 && outside > 10_000, "{inside} {outside}");
}
