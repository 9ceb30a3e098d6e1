//! Map timings, plain std (no harness): `cargo bench -p priboot-map --bench map -- FILE...`.
//! Prints one `key=value` line per map: build, generate_waypoints(2), get_waypoint per
//! query (driving, project_to_road) and waypoint_xodr per call; best of several runs.

use priboot_map::{LaneType, Location, Map};
use std::hint::black_box;
use std::time::{Duration, Instant};

fn best<T>(runs: usize, mut f: impl FnMut() -> T) -> (Duration, T) {
    let mut b = Duration::MAX;
    let mut last = None;
    for _ in 0..runs {
        let t = Instant::now();
        let r = black_box(f());
        b = b.min(t.elapsed());
        last = Some(r);
    }
    (b, last.expect("runs > 0"))
}

/// Deterministic query points: half near lane centres (within 8 m), half over the bounds.
fn queries(map: &Map, n: usize) -> Vec<Location> {
    let wps = map.generate_waypoints(2.0);
    let b = map.bounds();
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut rnd = move || {
        // xorshift64*: enough for spreading points, no dependency.
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|i| {
            if i % 2 == 0 {
                Location::new(
                    b.min_x + rnd() * (b.max_x - b.min_x),
                    b.min_y + rnd() * (b.max_y - b.min_y),
                    0.0,
                )
            } else {
                let w = &wps[(rnd() * wps.len() as f64) as usize % wps.len()];
                let (r, a) = (rnd() * 8.0, rnd() * std::f64::consts::TAU);
                let l = w.location();
                Location::new(l.x + r * a.cos(), l.y + r * a.sin(), l.z)
            }
        })
        .collect()
}

fn main() {
    let files: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    if files.is_empty() {
        eprintln!("usage: cargo bench -p priboot-map --bench map -- MAP.xodr...");
        return;
    }
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap_or_else(|e| panic!("{f}: {e}"));
        let (t_build, map) = best(7, || Map::from_xodr_str(&f, &text).expect("map builds"));
        let (t_gen, wps) = best(7, || map.generate_waypoints(2.0));
        let qs = queries(&map, 20_000);
        let (t_q, hits) = best(5, || {
            qs.iter()
                .filter(|q| map.get_waypoint(**q, true, LaneType::DRIVING).is_some())
                .count()
        });
        let near: Vec<Location> = qs.iter().skip(1).step_by(2).copied().collect();
        let (t_near, _) = best(5, || {
            near.iter()
                .filter(|q| map.get_waypoint(**q, true, LaneType::DRIVING).is_some())
                .count()
        });
        let (t_x, _) = best(5, || {
            wps.iter()
                .filter_map(|w| map.waypoint_xodr(w.road_id, w.lane_id, w.s))
                .count()
        });
        println!(
            "map={f} build_ms={:.2} generate_waypoints_2_ms={:.3} waypoints={} get_waypoint_ns={:.0} get_waypoint_near_ns={:.0} queries={} hits={hits} waypoint_xodr_ns={:.0} chords={}",
            t_build.as_secs_f64() * 1e3,
            t_gen.as_secs_f64() * 1e3,
            wps.len(),
            t_q.as_secs_f64() * 1e9 / qs.len() as f64,
            t_near.as_secs_f64() * 1e9 / near.len() as f64,
            qs.len(),
            t_x.as_secs_f64() * 1e9 / wps.len() as f64,
            map.index_segments()
        );
    }
}
