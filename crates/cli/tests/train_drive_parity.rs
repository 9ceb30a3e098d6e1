//! Train/drive parity: what the network is trained on (a driving log turned into samples by
//! the dataset loader, no augmentation) equals what the PRIBOOT agent is given in closed loop
//! at the same tick: the 224×224 BEV input and the 11-value measurement vector. A skew
//! between the two (a tick of lag, another normalisation, another drawing) would make a
//! well-trained network drive badly, and no loss curve would show it.
use priboot_agents::priboot::{
    BevInput, ConstantPolicy, PolicyError, PolicyOutput, PribootAgent, WaypointPolicy,
};
use priboot_dataset::{Dataset, Loader, LoaderConfig, Maps};
use priboot_routes::{read_route_file, RoutePlanner};
use priboot_sim::record::LogRecorder;
use priboot_sim::{run_route_with, MapContext, RunConfig, WorldConfig};
use std::path::Path;
use std::sync::{Arc, Mutex};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");
/// ImageNet normalisation, as the network input is written (facts §4.1).
const MEAN: [f32; 3] = [0.485, 0.456, 0.406];
const STD: [f32; 3] = [0.229, 0.224, 0.225];

type Seen = Arc<Mutex<Vec<(Vec<u8>, [f32; 11])>>>;

/// Keeps every BEV and measurement vector it is given; drives straight on at 5 m/s.
struct Recording(Seen);

impl WaypointPolicy for Recording {
    fn predict(&mut self, bev: &BevInput<'_>, m: &[f32; 11]) -> Result<PolicyOutput, PolicyError> {
        let rgb = bev.rgb.expect("the RGB network view");
        assert_eq!((rgb.width, rgb.height), (224, 224));
        self.0.lock().unwrap().push((rgb.data.clone(), *m));
        ConstantPolicy::straight(5.0).predict(bev, m)
    }
}

#[test]
fn the_loader_gives_the_network_what_the_agent_saw() {
    let dir = std::env::temp_dir().join(format!("priboot-parity-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();

    // A Bench2Drive route on Town01, with a little traffic so the BEV has actors in it.
    let file = read_route_file(Path::new(&format!("{DATA}/routes/bench2drive220.xml"))).unwrap();
    let route = file.routes.iter().find(|r| r.town == "Town01").unwrap();
    let map = Arc::new(priboot_map::Map::from_file(format!("{DATA}/maps/Town01.xodr")).unwrap());
    let ctx = Arc::new(MapContext::new(Arc::clone(&map)));
    let dense = RoutePlanner::new(&*ctx.map).plan(&route.keypoints).unwrap();
    let cfg = RunConfig {
        world: WorldConfig {
            vehicles: 10,
            walkers: 5,
            ..WorldConfig::default()
        },
        max_ticks: 160,
        ..RunConfig::default()
    };
    let seen: Seen = Arc::default();
    let mut agent = PribootAgent::new(Recording(Arc::clone(&seen)));
    let log_path = dir.join("RouteScenario_0_rep0.pdl");
    let mut recorder = LogRecorder::create(
        &log_path,
        "Town01",
        "RouteScenario_0",
        "parity",
        &dense.points,
        &[],
    )
    .unwrap();
    let run = run_route_with(
        &ctx,
        &dense,
        &[],
        "RouteScenario_0_rep0",
        0,
        &mut agent,
        &cfg,
        &mut recorder,
    )
    .unwrap();
    recorder.finish().unwrap();
    let seen = seen.lock().unwrap();
    assert_eq!(seen.len() as u64, run.ticks, "the network ran every tick");

    let ds = Dataset::open(&dir).unwrap();
    let mut maps = Maps::new();
    maps.insert("Town01", map);
    let loader = Loader::new(
        &ds,
        &mut maps,
        LoaderConfig {
            threads: 1,
            ..LoaderConfig::validation(16)
        },
    )
    .unwrap();
    let n = 224 * 224;
    let mut checked = 0;
    let mut moving = 0;
    for batch in loader.epoch(0) {
        let batch = batch.unwrap();
        for (i, id) in batch.samples.iter().enumerate() {
            let (rgb, m) = &seen[id.frame as usize];
            assert_eq!(
                &batch.measurements[i * 11..(i + 1) * 11],
                &m[..],
                "measurements of frame {}",
                id.frame
            );
            // The loader draws the normalised floats directly; the agent gets 8-bit RGB
            // (normalised by the policy): equal up to the 8-bit rounding.
            let img = &batch.images[i * 3 * n..(i + 1) * 3 * n];
            let worst = (0..3)
                .flat_map(|c| (0..n).map(move |k| (c, k)))
                .map(|(c, k)| {
                    let agent = (rgb[k * 3 + c] as f32 / 255.0 - MEAN[c]) / STD[c];
                    (img[c * n + k] - agent).abs()
                })
                .fold(0f32, f32::max);
            assert!(
                worst <= 0.5 / 255.0 / STD[2] + 1e-4,
                "frame {}: BEV differs by {worst}",
                id.frame
            );
            checked += 1;
            moving += usize::from(m[0] > 0.05);
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    assert!(checked >= 10, "{checked} samples compared");
    assert!(moving >= 5, "the ego moved in {moving} of them");
}
