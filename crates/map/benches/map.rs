//! Map timings, plain std (no harness): `cargo bench -p priboot-map --bench map -- FILE...`.
//! Prints one `key=value` line per map: build, generate_waypoints(2), get_waypoint per
//! query (driving, project_to_road) and waypoint_xodr per call; best of several runs.

use priboot_map::{LaneType, Location, Map};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// This thread's time on a CPU (Linux `/proc/thread-self/schedstat`), ns: on a shared,
/// loaded machine it leaves out the time spent waiting for a core. 0 where unavailable.
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(0)
}

/// Best wall time, and mean CPU time, over `runs` (the kernel's CPU clock for a thread
/// advances in scheduler ticks, so one short run can read 0: the mean over all runs is used).
fn best<T>(runs: usize, mut f: impl FnMut() -> T) -> ((Duration, Duration), T) {
    let mut b = Duration::MAX;
    let mut last = None;
    let c0 = cpu_ns();
    for _ in 0..runs {
        let t = Instant::now();
        let r = black_box(f());
        b = b.min(t.elapsed());
        last = Some(r);
    }
    let c = Duration::from_nanos(cpu_ns().saturating_sub(c0) / runs as u64);
    ((b, c), last.expect("runs > 0"))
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
        let (t_gen, wps) = best(50, || map.generate_waypoints(2.0));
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
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        let ns_per = |d: Duration, n: usize| d.as_secs_f64() * 1e9 / n as f64;
        println!(
            "map={f} build_ms={:.2} build_cpu_ms={:.2} generate_waypoints_2_ms={:.3} generate_waypoints_2_cpu_ms={:.3} waypoints={} get_waypoint_ns={:.0} get_waypoint_cpu_ns={:.0} get_waypoint_near_ns={:.0} get_waypoint_near_cpu_ns={:.0} queries={} hits={hits} waypoint_xodr_ns={:.0} chords={}",
            ms(t_build.0),
            ms(t_build.1),
            ms(t_gen.0),
            ms(t_gen.1),
            wps.len(),
            ns_per(t_q.0, qs.len()),
            ns_per(t_q.1, qs.len()),
            ns_per(t_near.0, near.len()),
            ns_per(t_near.1, near.len()),
            qs.len(),
            ns_per(t_x.0, wps.len()),
            map.index_segments()
        );
    }
}
