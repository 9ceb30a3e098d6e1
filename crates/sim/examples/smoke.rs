//! Quick look: load a town, spawn traffic, step, print counts and timing.
use priboot_sim::{Control, MapContext, World, WorldConfig};
use std::sync::Arc;
fn main() {
    let town = std::env::args().nth(1).unwrap_or_else(|| "Town01".into());
    let path = format!(
        "{}/../../../shared/data/maps/{town}.xodr",
        env!("CARGO_MANIFEST_DIR")
    );
    let t0 = std::time::Instant::now();
    let map = Arc::new(priboot_map::Map::from_file(&path).expect("map"));
    let ctx = Arc::new(MapContext::new(map));
    println!(
        "paths {} slots {} sidewalk slots {} build {:?}",
        ctx.graph.paths.len(),
        ctx.vehicle_slots.len(),
        ctx.sidewalk_slots.slots.len(),
        t0.elapsed()
    );
    let (p, d, _, _) = ctx.vehicle_slots[0];
    let (pt, yaw, _) = ctx.graph.path(p).pose_at(d, 0);
    let spawn = priboot_map::Transform {
        location: priboot_map::Location::new(pt[0], pt[1], pt[2]),
        rotation: priboot_map::Rotation {
            pitch: 0.0,
            yaw,
            roll: 0.0,
        },
    };
    let cfg = WorldConfig {
        vehicles: 60,
        walkers: 40,
        radius_m: None,
        ..WorldConfig::default()
    };
    let mut w = World::new(ctx, cfg, spawn);
    if std::env::var("EGO_AWAY").is_ok() {
        w.set_ego_pose(1e5, 1e5, 0.0, 0.0);
    }
    println!(
        "lights {} groups {} stops {} vehicles {} walkers {} statics {}",
        w.signals().lights.len(),
        w.signals().groups.len(),
        w.signals().stops.len(),
        w.vehicles().len(),
        w.walkers().len(),
        w.statics().len()
    );
    for st in w.statics() {
        if let Some(lp) = w.graph().locate(
            st.pose[0],
            st.pose[1],
            None,
            priboot_map::LaneType::DRIVING,
            5.0,
        ) {
            let p = w.graph().path(lp.path);
            if lp.lateral.abs() < 0.5 * p.width + st.extent[1] {
                println!(
                    "static {} {} inside lane road {} lane {} lateral {:.2} width {:.2}",
                    st.id, st.type_id, p.road_id, p.lane_id, lp.lateral, p.width
                );
            }
        }
    }
    let t0 = std::time::Instant::now();
    let n = 20000;
    let mut coll = 0;
    for _ in 0..n {
        coll += w.step(Control::brake(1.0)).collisions.len();
    }
    let el = t0.elapsed().as_secs_f64();
    let mean_v: f64 =
        w.vehicles().iter().map(|v| v.speed_mps).sum::<f64>() / w.vehicles().len() as f64;
    let moving = w.vehicles().iter().filter(|v| v.speed_mps > 0.5).count();
    println!(
        "{n} steps {:.0} steps/s, collisions {coll}, mean bg speed {mean_v:.2}, moving {moving}",
        n as f64 / el
    );
    for v in w.vehicles().iter().filter(|v| v.speed_mps < 0.5) {
        let p = w.graph().path(v.path);
        let de = (v.pose[0] - w.ego().x).hypot(v.pose[1] - w.ego().y);
        let light = w.signals().light_of_approach[v.path as usize]
            .map(|l| format!("{:?}", w.signals().lights[l as usize].state));
        let others: Vec<String> = w
            .vehicles()
            .iter()
            .filter(|o| o.id != v.id && (o.path == v.path || v.plan.contains(&o.path)))
            .map(|o| format!("{}@{}:{:.1}", o.id, o.path, o.d))
            .collect();
        let walk = w
            .walkers()
            .iter()
            .filter(|x| {
                x.is_crossing() && (x.pose[0] - v.pose[0]).hypot(x.pose[1] - v.pose[1]) < 30.0
            })
            .count();
        println!(
            "  path {} d {:.1} plan {:?} others {:?} walkers_near {}",
            v.path, v.d, v.plan, others, walk
        );
        println!(
            "stopped id {} {:?} junction {} rem {:.1} ego_dist {:.0} light {:?} plan0_j {}",
            v.id,
            v.reason,
            p.junction_id,
            p.length - v.d,
            de,
            light,
            v.plan
                .first()
                .map(|&q| w.graph().path(q).junction_id)
                .unwrap_or(-9)
        );
    }
}
