//! The PRIBOOT part of `priboot demo` (torch builds only): the PRIBOOT agent on the shipped
//! checkpoint (`assets/demo-model`), a given one, or (`--train`, or the shipped one missing)
//! a small Lite0 model trained here on expert demonstrations of short training routes of
//! the demo town, driving the first demo routes, and a replay GIF of the first one with the
//! agent's debug overlay (waypoints, aim, rule bar).

use super::super::learned::TorchPolicy;
use super::super::{collect, routes, train};
use super::DemoArgs;
use anyhow::Context;
use priboot_agents::priboot::overlay::draw_step;
use priboot_agents::priboot::PribootAgent;
use priboot_bev::{BevConfig, BevRenderer, Preset, RgbImage};
use priboot_map::Map;
use priboot_sim::{evaluate, Agent, Control, EvalOptions, Observation, RunConfig, WorldConfig};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Ticks between replay GIF frames (0.5 s at 20 Hz).
const GIF_EVERY: u64 = 10;

/// What the PRIBOOT part produced, for the report.
pub struct PribootPart {
    pub results: PathBuf,
    /// Route ids PRIBOOT drove (`RouteScenario_<id>_rep0`).
    pub route_ids: Vec<String>,
    pub gif: Option<PathBuf>,
    pub train_samples: String,
    /// (stage, seconds).
    pub seconds: Vec<(&'static str, f64)>,
    pub weights: Option<PathBuf>,
    /// The checkpoint driven when none was trained in this run (for the report).
    pub checkpoint_note: Option<String>,
}

/// The checkpoint shipped with the sources (`assets/demo-model`, README there: the exact
/// command that made it). Found through the source tree this binary was built from.
pub fn shipped_checkpoint() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/demo-model")
}

/// The agent that records a BEV frame with its debug overlay every `GIF_EVERY` ticks of
/// the first route it drives.
struct Recording {
    inner: PribootAgent<TorchPolicy>,
    bev: BevRenderer,
    frames: Arc<Mutex<Vec<RgbImage>>>,
    /// Whether frames are kept (not with `--no-gif`).
    record: bool,
    routes_started: usize,
    tick: u64,
}

impl Agent for Recording {
    fn name(&self) -> &str {
        "priboot"
    }
    fn setup(&mut self, route: &[priboot_routes::RoutePoint]) {
        self.inner.setup(route);
        self.routes_started += 1;
        self.tick = 0;
    }
    fn wants_bev(&self) -> bool {
        self.inner.wants_bev()
    }
    fn wants_network_bev(&self) -> bool {
        self.inner.wants_network_bev()
    }
    fn run_step(&mut self, obs: &Observation<'_>) -> Control {
        let control = self.inner.run_step(obs);
        if self.record && self.routes_started == 1 && self.tick % GIF_EVERY == 0 {
            if let Some(d) = self.inner.last_debug() {
                let mut img = self.bev.render_rgb(obs.snapshot);
                draw_step(&mut img, d);
                // Half size: a few hundred frames stay in memory until the route ends.
                self.frames
                    .lock()
                    .expect("one agent writes")
                    .push(half(&img));
            }
        }
        self.tick += 1;
        control
    }
}

/// 2×2 box downsampling.
fn half(img: &RgbImage) -> RgbImage {
    let (w, h) = (img.width / 2, img.height / 2);
    let mut out = RgbImage::new(w, h);
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let at = |yy: usize, xx: usize| img.data[(yy * img.width + xx) * 3 + c] as u32;
                let s = at(2 * y, 2 * x)
                    + at(2 * y, 2 * x + 1)
                    + at(2 * y + 1, 2 * x)
                    + at(2 * y + 1, 2 * x + 1);
                out.data[(y * w + x) * 3 + c] = ((s + 2) / 4) as u8;
            }
        }
    }
    out
}

fn write_gif(path: &Path, frames: &[RgbImage]) -> anyhow::Result<()> {
    let first = frames.first().context("no frames")?;
    let file =
        std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let (w, h) = (first.width as u16, first.height as u16);
    let mut enc = gif::Encoder::new(std::io::BufWriter::new(file), w, h, &[])
        .with_context(|| format!("writing {}", path.display()))?;
    enc.set_repeat(gif::Repeat::Infinite)?;
    for f in frames {
        let mut frame = gif::Frame::from_rgb_speed(w, h, &f.data, 10);
        // 0.5 s of driving per frame, played at 4× speed.
        frame.delay = 12;
        enc.write_frame(&frame)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// The lite0 ImageNet weights: `--backbone-weights`, else `PRIBOOT_LITE0_WEIGHTS` (what
/// `source <(scripts/setup_torch.sh --env)` exports) when that file exists.
fn lite0_weights(a: &DemoArgs) -> Option<PathBuf> {
    a.backbone_weights.clone().or_else(|| {
        std::env::var_os("PRIBOOT_LITE0_WEIGHTS")
            .map(PathBuf::from)
            .filter(|p| p.is_file())
    })
}

pub fn run(
    a: &DemoArgs,
    out: &Path,
    town: &Path,
    demo_routes: &Path,
) -> anyhow::Result<PribootPart> {
    let mut seconds = Vec::new();
    let train_dir = out.join("train");
    let results = out.join("results_priboot.json");

    let weights = lite0_weights(a);
    let shipped = shipped_checkpoint();
    let shipped_ok = shipped.join(priboot_model::model::WEIGHTS_FILE).is_file();
    let (checkpoint, train_samples, checkpoint_note) = match &a.checkpoint {
        Some(c) => (
            c.clone(),
            format!("none (the given checkpoint {})", c.display()),
            Some(format!("the given checkpoint `{}`", c.display())),
        ),
        None if !a.train && shipped_ok => (
            shipped.clone(),
            "none (the shipped checkpoint)".to_string(),
            Some(format!(
                "the shipped checkpoint `assets/demo-model` (`{}`, trained by `priboot \
                 experiment paper --scale small`: its README.md has the commands)",
                shipped.display()
            )),
        ),
        None => {
            if !a.train {
                eprintln!(
                    "priboot demo: the shipped PRIBOOT checkpoint {} is missing (no {}); \
                     collecting demonstrations and training a small model instead, which \
                     takes tens of minutes on two cores (--checkpoint DIR drives another one)",
                    shipped.display(),
                    priboot_model::model::WEIGHTS_FILE
                );
            }
            let samples = collect_and_train(a, out, town, &weights, &mut seconds)?;
            (train_dir.join("best"), samples, None)
        }
    };
    println!("  PRIBOOT checkpoint: {}", checkpoint.display());
    let t = Instant::now();
    let device = priboot_model::tch::Device::Cpu;
    priboot_model::set_threads(2);
    TorchPolicy::load(&checkpoint, device)?;
    let file = priboot_routes::read_route_file(demo_routes)
        .with_context(|| format!("reading {}", demo_routes.display()))?;
    let ids: Vec<String> = file
        .routes
        .iter()
        .take(a.priboot_routes.max(1))
        .map(|r| r.id.clone())
        .collect();
    let map_path = out.join(format!("{}.xodr", file.routes[0].town));
    let map =
        Map::from_file(&map_path).with_context(|| format!("loading {}", map_path.display()))?;
    let frames: Arc<Mutex<Vec<RgbImage>>> = Arc::default();
    let opts = EvalOptions {
        maps_dir: out.to_path_buf(),
        // One route at a time: the network takes both cores.
        jobs: 1,
        repetitions: 1,
        subset: Some(ids.clone()),
        skip_missing_maps: false,
        seed: a.seed,
        run: RunConfig {
            max_ticks: (a.priboot_max_s * 20.0).round().max(1.0) as u64,
            ..RunConfig::default()
        },
        output: results.clone(),
        resume: false,
        replay_dir: Some(out.join("replay_priboot")),
        replay_gif: false,
        log_dir: None,
    };
    let (ckpt, f, record) = (checkpoint.clone(), Arc::clone(&frames), !a.no_gif);
    let factory = move || -> Box<dyn Agent> {
        Box::new(Recording {
            inner: PribootAgent::new(
                TorchPolicy::load(&ckpt, device).expect("the checkpoint loaded a moment ago"),
            ),
            bev: BevRenderer::new(&map, BevConfig::new(Preset::Faithful)),
            frames: Arc::clone(&f),
            record,
            routes_started: 0,
            tick: 0,
        })
    };
    evaluate(&file, &opts, &factory, |done, finished, total| {
        println!(
            "  {finished}/{total} {}: {} ({:.2} km)",
            done.route_id, done.record.status, done.km_driven
        );
    })
    .with_context(|| format!("driving {} with PRIBOOT", demo_routes.display()))?;
    seconds.push(("PRIBOOT driving", t.elapsed().as_secs_f64()));
    let frames = frames.lock().expect("the run is over");
    let gif = if frames.is_empty() {
        None
    } else {
        let p = out
            .join("replay_priboot")
            .join(format!("{}_overlay.gif", ids[0]));
        write_gif(&p, &frames)?;
        Some(p)
    };
    Ok(PribootPart {
        results,
        route_ids: ids,
        gif,
        train_samples,
        seconds,
        weights,
        checkpoint_note,
    })
}

/// Expert demonstrations on short training routes, then a small Lite0 model trained on
/// them; returns the sample counts.
fn collect_and_train(
    a: &DemoArgs,
    out: &Path,
    town: &Path,
    weights: &Option<PathBuf>,
    seconds: &mut Vec<(&'static str, f64)>,
) -> anyhow::Result<String> {
    let train_routes = out.join("train_routes.xml");
    let data = out.join("data");
    let train_dir = out.join("train");
    // Short training routes: a 1 km demo route is ~3k frames at 20 Hz, and a training step
    // costs ~0.15 s per sample on two cores.
    let t = Instant::now();
    routes::generate::run(routes::generate::GenerateArgs {
        map: town.to_path_buf(),
        count: a.train_routes,
        length: a.train_route_length.clone(),
        seed: a.seed + 1000,
        spacing: 80.0,
        first_id: 100,
        scenarios: false,
        scenario_gap: "150-400".into(),
        scenario_types: None,
        output: train_routes.clone(),
    })?;
    // A rerun starts the data and the model afresh (train refuses a folder holding a run).
    for d in [&data, &train_dir] {
        if d.exists() {
            std::fs::remove_dir_all(d).with_context(|| format!("clearing {}", d.display()))?;
        }
    }
    collect::run(collect::CollectArgs {
        routes: train_routes.clone(),
        maps: out.to_path_buf(),
        agent: "expert".into(),
        output: data.clone(),
        routes_subset: None,
        jobs: a.jobs,
        seed: a.seed,
        vehicles: WorldConfig::default().vehicles,
        walkers: WorldConfig::default().walkers,
        skip_missing_maps: false,
        resume: false,
    })?;
    seconds.push(("expert demonstrations", t.elapsed().as_secs_f64()));

    let t = Instant::now();
    let mut cfg = serde_json::json!({
        "model": { "backbone": "efficientnet_lite0" },
        "epochs": a.train_epochs,
        "batch_size": 32,
        "patience": 30,
    });
    if let Some(w) = weights {
        cfg["backbone_weights"] = serde_json::json!(w);
        // As `experiment paper --scale small`: the ImageNet stages up to 5 stay frozen, a
        // step ~2.6× cheaper on the CPU (docs/experiment.md).
        cfg["model"]["freeze_backbone_stages"] = serde_json::json!(6);
    }
    let cfg_path = out.join("train_config.json");
    std::fs::write(&cfg_path, serde_json::to_string_pretty(&cfg)? + "\n")
        .with_context(|| format!("writing {}", cfg_path.display()))?;
    train::run(train::TrainArgs {
        data: vec![data.clone()],
        config: Some(cfg_path),
        output: train_dir.clone(),
        resume: false,
        device: "cpu".into(),
        epochs: None,
        maps: Some(out.to_path_buf()),
        val_fraction: 0.25,
        val_routes: None,
        no_augment: false,
        threads: 2,
        loader_threads: 2,
        quiet: false,
    })?;
    seconds.push(("training", t.elapsed().as_secs_f64()));
    let data_cfg: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(train_dir.join("data_config.json"))
            .context("reading the run's data_config.json")?,
    )?;
    let train_samples = format!(
        "{} training and {} validation samples",
        data_cfg["train_samples"], data_cfg["val_samples"]
    );

    Ok(train_samples)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_checkpoint_loads_as_the_agent_s_policy() {
        let ckpt = shipped_checkpoint();
        let policy = TorchPolicy::load(&ckpt, priboot_model::tch::Device::Cpu);
        assert!(policy.is_ok(), "{:#}", policy.err().unwrap());
        // Within the 20 MB the repository allows for it.
        let bytes = std::fs::metadata(ckpt.join(priboot_model::model::WEIGHTS_FILE))
            .unwrap()
            .len();
        assert!(bytes <= 20_000_000, "{bytes} bytes");
    }
}
