//! `cargo bench -p priboot-scoring`: load + score a synthetic 10,000-route results file, side by
//! side with a plain-Python scorer using the Leaderboard's formulas on the same file.

use priboot_scoring::results::*;
use priboot_scoring::{load_results, merge, messages, ScoringRules};
use std::time::Instant;

/// Deterministic pseudo-random numbers (xorshift): the file is the same on every machine.
struct Xorshift(u64);
impl Xorshift {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn synthetic(routes: usize) -> ResultsFile {
    let mut rng = Xorshift(0x5eed_1234_abcd_0001);
    let at = messages::MessageLocation {
        x: 12.5,
        y: -40.25,
        z: 0.1,
    };
    let records = (0..routes)
        .map(|i| {
            let mut inf = InfractionLists::default();
            for _ in 0..(rng.next() * 4.0) as usize {
                inf.collisions_vehicle.push(messages::collision(
                    "vehicle.tesla.model3",
                    i as u64,
                    at,
                ));
            }
            if rng.next() < 0.2 {
                inf.red_light.push(messages::red_light(7, at));
            }
            for _ in 0..4 {
                inf.min_speed_infractions
                    .push(messages::min_speed(40.0 + 60.0 * rng.next()));
            }
            if rng.next() < 0.3 {
                inf.outside_route_lanes.push(messages::outside_route_lanes(
                    10.0 * rng.next(),
                    5.0 * rng.next(),
                ));
            }
            let rc = if rng.next() < 0.7 {
                100.0
            } else {
                (rng.next() * 10000.0).round() / 100.0
            };
            RouteRecord {
                index: Some(i as i64),
                route_id: format!("RouteScenario_{i}_rep0"),
                scenario_name: None,
                weather_id: None,
                save_name: None,
                status: if rc == 100.0 {
                    "Completed"
                } else {
                    "Failed - Agent got blocked"
                }
                .into(),
                num_infractions: inf.total(),
                infractions: inf,
                scores: RouteScores {
                    score_route: rc,
                    score_penalty: 1.0,
                    score_composed: rc,
                },
                meta: RouteMeta {
                    route_length: 500.0 + 9000.0 * rng.next(),
                    duration_game: 600.0,
                    duration_system: 120.0,
                },
                town_name: None,
            }
        })
        .collect();
    ResultsFile {
        checkpoint: Checkpoint {
            global_record: None,
            progress: Some([routes as u64, routes as u64]),
            records,
        },
        entry_status: Some("Finished".into()),
        eligible: Some(true),
        sensors: Some(vec![]),
        values: None,
        labels: None,
        b2d_driving_score: None,
        b2d_success_rate: None,
        b2d_eval_num: None,
    }
}

fn main() {
    let routes = 10_000;
    let dir = std::env::temp_dir().join("priboot-bench-scoring");
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("results_10k.json");
    priboot_scoring::write_results(&path, &synthetic(routes)).expect("write synthetic file");
    let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);

    let mut best = f64::INFINITY;
    let mut ds = 0.0;
    for _ in 0..5 {
        let t0 = Instant::now();
        let loaded = load_results(&path).expect("load");
        let eval = merge(vec![loaded], false).expect("merge");
        let (_, global) = eval.score(ScoringRules::default());
        best = best.min(t0.elapsed().as_secs_f64());
        ds = global.driving_score.mean;
    }
    println!(
        "priboot-scoring: {routes} routes, {:.1} MB: load + score {:.3} s (best of 5), DS {ds}",
        bytes as f64 / 1e6,
        best
    );
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scripts/lb_reference_score.py"
    );
    match std::process::Command::new("python3")
        .arg(script)
        .arg(&path)
        .output()
    {
        Ok(out) if out.status.success() => {
            let py: f64 = String::from_utf8_lossy(&out.stdout)
                .trim()
                .parse()
                .unwrap_or(f64::NAN);
            println!(
                "python LB-formula scorer: {py:.3} s (best of 3) -> priboot is {:.1}x faster",
                py / best
            );
        }
        _ => println!("python LB-formula scorer: python3 not available, skipped"),
    }
}
