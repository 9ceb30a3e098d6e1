//! Agent step benchmark (issue #8): the PRIBOOT agent on a checkpoint driving a route in
//! closed loop, each step timed in three parts: the BEV (the 224×224 network view drawn
//! from the world snapshot, as the runner draws it for `wants_network_bev` agents), the
//! network (`policy_ms`: input tensor, forward, read-back) and the control rules
//! (`control_ms`). Prints p50 / p90 / mean of each and of their per-step sum.
//!
//! ```text
//! cargo run --release -p priboot-cli --features torch --example agent_step -- \
//!     --checkpoint CKPT --routes routes.xml --maps DIR [--steps 500] [--threads 2] [--warmup 20]
//! ```
//! The first `--warmup` steps (libtorch's first calls allocate) are driven but not counted.

// TorchPolicy is compiled in from the CLI binary's source: the CLI has no library target.
#[path = "../src/cmd/learned.rs"]
mod learned;

use anyhow::{bail, Context};
use learned::TorchPolicy;
use priboot_agents::priboot::PribootAgent;
use priboot_bev::{BevConfig, BevRenderer, Preset};
use priboot_map::Map;
use priboot_sim::{evaluate, Agent, Control, EvalOptions, Observation, RunConfig};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Per-step times, ms: BEV, network, control.
type Samples = Arc<Mutex<Vec<[f64; 3]>>>;

/// The agent with the BEV drawn (and timed) inside its step instead of by the runner.
struct TimedAgent {
    inner: PribootAgent<TorchPolicy>,
    bev: BevRenderer,
    samples: Samples,
}

impl Agent for TimedAgent {
    fn name(&self) -> &str {
        "priboot"
    }
    fn setup(&mut self, route: &[priboot_routes::RoutePoint]) {
        self.inner.setup(route);
    }
    // The runner draws nothing: this agent draws the network view itself, timed.
    fn wants_bev(&self) -> bool {
        false
    }
    fn run_step(&mut self, obs: &Observation<'_>) -> Control {
        let t0 = Instant::now();
        let img = self.bev.render_network_rgb(obs.snapshot);
        let bev_ms = t0.elapsed().as_secs_f64() * 1e3;
        let with_bev = Observation {
            bev: Some(&img),
            ..*obs
        };
        let control = self.inner.run_step(&with_bev);
        let d = self.inner.last_debug().expect("every step is recorded");
        self.samples
            .lock()
            .expect("one agent writes")
            .push([bev_ms, d.policy_ms, d.control_ms]);
        control
    }
}

struct Args {
    checkpoint: PathBuf,
    routes: PathBuf,
    maps: PathBuf,
    steps: usize,
    warmup: usize,
    threads: i32,
}

fn parse_args() -> anyhow::Result<Args> {
    let mut a = Args {
        checkpoint: PathBuf::new(),
        routes: PathBuf::new(),
        maps: PathBuf::new(),
        steps: 500,
        warmup: 20,
        threads: 2,
    };
    let mut it = std::env::args().skip(1);
    while let Some(k) = it.next() {
        let v = it.next().with_context(|| format!("{k} needs a value"))?;
        match k.as_str() {
            "--checkpoint" => a.checkpoint = v.into(),
            "--routes" => a.routes = v.into(),
            "--maps" => a.maps = v.into(),
            "--steps" => a.steps = v.parse().context("--steps")?,
            "--warmup" => a.warmup = v.parse().context("--warmup")?,
            "--threads" => a.threads = v.parse().context("--threads")?,
            _ => bail!("unknown option {k}"),
        }
    }
    if a.checkpoint.as_os_str().is_empty() || a.routes.as_os_str().is_empty() {
        bail!("usage: agent_step --checkpoint CKPT --routes FILE --maps DIR [--steps N] [--threads N] [--warmup N]");
    }
    Ok(a)
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn row(name: &str, v: &mut [f64]) {
    v.sort_by(f64::total_cmp);
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "{name:<26} p50 {:7.2}  p90 {:7.2}  mean {:7.2}",
        quantile(v, 0.5),
        quantile(v, 0.9),
        mean
    );
}

fn main() -> anyhow::Result<()> {
    let a = parse_args()?;
    priboot_model::set_threads(a.threads);
    let device = priboot_model::tch::Device::Cpu;
    let file = priboot_routes::read_route_file(&a.routes)
        .with_context(|| format!("reading {}", a.routes.display()))?;
    let Some(first) = file.routes.first() else {
        bail!("{}: no routes", a.routes.display());
    };
    let map_path = a.maps.join(format!("{}.xodr", first.town));
    let map = Arc::new(
        Map::from_file(&map_path).with_context(|| format!("loading {}", map_path.display()))?,
    );
    TorchPolicy::load(&a.checkpoint, device)?;
    let samples: Samples = Arc::default();
    let out_dir = std::env::temp_dir().join(format!("priboot-agent-step-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir)?;
    let total = a.steps + a.warmup;
    let opts = EvalOptions {
        maps_dir: a.maps.clone(),
        jobs: 1,
        repetitions: 1,
        subset: Some(vec![first.id.clone()]),
        skip_missing_maps: false,
        seed: 0,
        run: RunConfig {
            // A hard stop once enough steps are timed (an untrained network may never
            // finish the route).
            max_ticks: total as u64,
            ..RunConfig::default()
        },
        output: out_dir.join("results.json"),
        resume: false,
        replay_dir: None,
        replay_gif: false,
        log_dir: None,
    };
    let (ckpt, s) = (a.checkpoint.clone(), Arc::clone(&samples));
    let factory = move || -> Box<dyn Agent> {
        Box::new(TimedAgent {
            inner: PribootAgent::new(
                TorchPolicy::load(&ckpt, device).expect("the checkpoint loaded a moment ago"),
            ),
            bev: BevRenderer::new(&map, BevConfig::new(Preset::Faithful)),
            samples: Arc::clone(&s),
        })
    };
    let t0 = Instant::now();
    evaluate(&file, &opts, &factory, |_, _, _| {})
        .with_context(|| format!("driving {}", a.routes.display()))?;
    let wall = t0.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&out_dir);
    let all = samples.lock().expect("the run is over").clone();
    if all.len() <= a.warmup {
        bail!(
            "the route ended after {} steps, fewer than the {} warm-up steps",
            all.len(),
            a.warmup
        );
    }
    let timed = &all[a.warmup..];
    let mut cols: [Vec<f64>; 4] = Default::default();
    for s in timed {
        for k in 0..3 {
            cols[k].push(s[k]);
        }
        cols[3].push(s[0] + s[1] + s[2]);
    }
    println!(
        "checkpoint {} ({} threads), route {} of {}: {} steps timed ({} warm-up), {wall:.1} s wall",
        a.checkpoint.display(),
        a.threads,
        first.id,
        a.routes.display(),
        timed.len(),
        a.warmup
    );
    for (name, v) in [
        "BEV (224x224 view) ms",
        "network ms",
        "control ms",
        "step total ms",
    ]
    .iter()
    .zip(cols.iter_mut())
    {
        row(name, v);
    }
    if timed.len() < a.steps {
        println!(
            "note: the route ended early; {} of {} steps",
            timed.len(),
            a.steps
        );
    }
    Ok(())
}
