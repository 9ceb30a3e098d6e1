//! Agent step benchmark (issue #8): the PRIBOOT agent on a checkpoint driving a route in
//! closed loop, each step timed in three parts: the BEV (the 224×224 network view drawn
//! from the world snapshot, as the runner draws it for `wants_network_bev` agents), the
//! network (`policy_ms`: input buffer, forward, read-back) and the control rules
//! (`control_ms`). Prints p50 / p90 / mean of each and of their per-step sum, wall time and
//! the process's CPU time (all threads; on a shared machine the wall time mostly measures
//! the other processes).
//!
//! Then the network alone, the same input every call, in the variants the driving path was
//! built from, interleaved call by call so that a changing machine load hits all alike:
//! `eval` (the network's eval-mode `forward_t` under no_grad, a new input tensor per call:
//! the path before the inference work), `folded` (BatchNorm folded into the convolutions,
//! reused input buffer) and `folded+cl` (the same, channels-last: what `TorchPolicy` drives).
//!
//! ```text
//! cargo run --release -p priboot-cli --features torch --example agent_step -- \
//!     --checkpoint CKPT --routes routes.xml --maps DIR [--route ID] [--steps 500] [--threads 2] \
//!     [--warmup 20] [--layout cl|nchw] [--net-calls 100]
//! ```
//! The first `--warmup` steps (libtorch's first calls allocate) are driven but not counted.
//! `scripts/bench_agent_step.sh` runs it for lite0 and b0 next to the PyTorch reference.

// TorchPolicy is compiled in from the CLI binary's source: the CLI has no library target.
#[path = "../src/cmd/learned.rs"]
mod learned;

use anyhow::{bail, Context};
use learned::TorchPolicy;
use priboot_agents::priboot::PribootAgent;
use priboot_bev::{BevConfig, BevRenderer, Preset};
use priboot_map::Map;
use priboot_model::inference::process_cpu_time_s;
use priboot_model::tch::{Device, Kind, Tensor};
use priboot_model::{Inference, Layout, Model};
use priboot_sim::BevView;
use priboot_sim::{evaluate, Agent, Control, EvalOptions, Observation, RunConfig};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Per-step times, ms: BEV, network, control (wall), then BEV, agent step (CPU).
type Samples = Arc<Mutex<Vec<[f64; 5]>>>;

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
        if self.samples.lock().expect("one agent writes").is_empty() {
            // The runner's worker thread, not main: libtorch's intra-op count is per thread.
            println!(
                "libtorch intra-op threads in the driving thread: {}",
                priboot_model::tch::get_num_threads()
            );
        }
        let (t0, c0) = (Instant::now(), process_cpu_time_s());
        // The view the runner would draw for this checkpoint: RGB, or the 14 masks.
        let (img, masks) = match self.inner.bev_view() {
            BevView::NetworkMasks => (None, Some(self.bev.render_mask_tensor(obs.snapshot))),
            _ => (Some(self.bev.render_network_rgb(obs.snapshot)), None),
        };
        let (bev_ms, c1) = (t0.elapsed().as_secs_f64() * 1e3, process_cpu_time_s());
        let with_bev = Observation {
            bev: img.as_ref(),
            masks: masks.as_deref(),
            ..*obs
        };
        let control = self.inner.run_step(&with_bev);
        let c2 = process_cpu_time_s();
        let d = self.inner.last_debug().expect("every step is recorded");
        self.samples.lock().expect("one agent writes").push([
            bev_ms,
            d.policy_ms,
            d.control_ms,
            (c1 - c0) * 1e3,
            (c2 - c1) * 1e3,
        ]);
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
    layout: Layout,
    net_calls: usize,
    /// Route id in the file (default: the first).
    route: Option<String>,
}

fn parse_args() -> anyhow::Result<Args> {
    let mut a = Args {
        checkpoint: PathBuf::new(),
        routes: PathBuf::new(),
        maps: PathBuf::new(),
        steps: 500,
        warmup: 20,
        threads: 2,
        layout: Layout::ChannelsLast,
        net_calls: 100,
        route: None,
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
            "--route" => a.route = Some(v),
            "--net-calls" => a.net_calls = v.parse().context("--net-calls")?,
            "--layout" => {
                a.layout = match v.as_str() {
                    "cl" => Layout::ChannelsLast,
                    "nchw" => Layout::Contiguous,
                    _ => bail!("--layout is cl or nchw, not {v:?}"),
                }
            }
            _ => bail!("unknown option {k}"),
        }
    }
    if a.checkpoint.as_os_str().is_empty() || a.routes.as_os_str().is_empty() {
        bail!("usage: agent_step --checkpoint CKPT --routes FILE --maps DIR [--route ID] [--steps N] [--threads N] [--warmup N] [--layout cl|nchw] [--net-calls N]");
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
    let device = Device::Cpu;
    let load_before = load_average();
    let file = priboot_routes::read_route_file(&a.routes)
        .with_context(|| format!("reading {}", a.routes.display()))?;
    let first = match &a.route {
        None => file.routes.first(),
        Some(id) => file.routes.iter().find(|r| &r.id == id),
    };
    let Some(first) = first else {
        bail!("{}: no route {:?}", a.routes.display(), a.route);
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
    let (ckpt, s, layout) = (a.checkpoint.clone(), Arc::clone(&samples), a.layout);
    let factory = move || -> Box<dyn Agent> {
        Box::new(TimedAgent {
            inner: PribootAgent::new(
                TorchPolicy::load_with(&ckpt, device, layout)
                    .expect("the checkpoint loaded a moment ago"),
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
    let mut cols: [Vec<f64>; 7] = Default::default();
    for s in timed {
        for k in 0..3 {
            cols[k].push(s[k]);
        }
        cols[3].push(s[0] + s[1] + s[2]);
        cols[4].push(s[3]);
        cols[5].push(s[4]);
        cols[6].push(s[3] + s[4]);
    }
    println!(
        "checkpoint {} ({} threads, {:?}), route {} of {}: {} steps timed ({} warm-up), {wall:.1} s wall",
        a.checkpoint.display(),
        a.threads,
        a.layout,
        first.id,
        a.routes.display(),
        timed.len(),
        a.warmup
    );
    println!(
        "load average before {load_before}, after {}",
        load_average()
    );
    for (name, v) in [
        "BEV (224x224 view) ms",
        "network ms",
        "control ms",
        "step total ms",
        "BEV CPU ms",
        "network+control CPU ms",
        "step total CPU ms",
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
    // On a fresh thread, as the runner drives on one (libtorch's OpenMP team is per calling
    // thread; on the main thread these calls ran ~10x slower here under load).
    let (ckpt, calls) = (a.checkpoint.clone(), a.net_calls);
    std::thread::spawn(move || network_variants(&ckpt, calls))
        .join()
        .map_err(|_| anyhow::anyhow!("the network timing thread panicked"))??;
    println!("load average at the end {}", load_average());
    Ok(())
}

/// The 1-minute load average, as /proc/loadavg has it.
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into())
}

#[derive(Clone, Copy)]
enum Variant {
    Eval,
    Folded,
    FoldedCl,
}

/// The network alone at batch 1: `calls` rounds (after 5 warm-up rounds), each calling
/// every variant once on the same input; p50 / p90 wall and p50 CPU, and the largest
/// difference of the waypoints from the eval-mode path.
fn network_variants(checkpoint: &std::path::Path, calls: usize) -> anyhow::Result<()> {
    let eval = Model::load(checkpoint, Device::Cpu)?;
    let c = eval.config().clone();
    let mut folded = Inference::new(Model::load(checkpoint, Device::Cpu)?, Layout::Contiguous);
    let mut cl = Inference::new(Model::load(checkpoint, Device::Cpu)?, Layout::ChannelsLast);
    priboot_model::tch::manual_seed(0);
    let shape = [1, c.in_channels, c.crop_size, c.crop_size];
    let image = Tensor::randn(shape, (Kind::Float, Device::Cpu));
    let n = image.numel();
    let mut host = vec![0f32; n];
    image.copy_data(&mut host, n);
    let vm: Vec<f32> = (0..c.measurements).map(|i| 0.1 * i as f32).collect();
    let mut run = |v: Variant| -> anyhow::Result<Vec<[f32; 2]>> {
        Ok(match v {
            Variant::Eval => {
                // The path before: a fresh input tensor, the eval-mode forward, read-back.
                let x = Tensor::from_slice(&host).view(shape);
                let m = Tensor::from_slice(&vm).view([1, c.measurements]);
                let p = eval.predict(&x, &m)?;
                let w = Vec::<f32>::try_from(p.waypoints.flatten(0, -1))?;
                let _speed = p.speed.double_value(&[0, 0]);
                w.chunks_exact(2).map(|p| [p[0], p[1]]).collect()
            }
            Variant::Folded | Variant::FoldedCl => {
                let inf = if matches!(v, Variant::Folded) {
                    &mut folded
                } else {
                    &mut cl
                };
                inf.image_input().copy_from_slice(&host);
                inf.measurements_input().copy_from_slice(&vm);
                inf.run()?.waypoints
            }
        })
    };
    let variants = [
        ("eval (before)", Variant::Eval),
        ("folded", Variant::Folded),
        ("folded+cl (driving)", Variant::FoldedCl),
    ];
    let reference = run(Variant::Eval)?;
    let mut wall: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut cpu: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut diff = vec![0f32; variants.len()];
    for round in 0..calls + 5 {
        for (k, &(_, v)) in variants.iter().enumerate() {
            let (t0, c0) = (Instant::now(), process_cpu_time_s());
            let w = run(v)?;
            let (ms, cms) = (
                t0.elapsed().as_secs_f64() * 1e3,
                (process_cpu_time_s() - c0) * 1e3,
            );
            for (a, b) in w.iter().flatten().zip(reference.iter().flatten()) {
                diff[k] = diff[k].max((a - b).abs());
            }
            if round >= 5 {
                wall[k].push(ms);
                cpu[k].push(cms);
            }
        }
    }
    println!(
        "network alone, batch 1, {} threads (own thread), {calls} interleaved calls each (load average {}):",
        priboot_model::tch::get_num_threads(),
        load_average()
    );
    for (k, (name, _)) in variants.iter().enumerate() {
        wall[k].sort_by(f64::total_cmp);
        cpu[k].sort_by(f64::total_cmp);
        println!(
            "  {name:<22} wall p50 {:7.2}  p90 {:7.2}  CPU p50 {:7.2} ms   max |dwaypoint| vs eval {:.1e} m",
            quantile(&wall[k], 0.5),
            quantile(&wall[k], 0.9),
            quantile(&cpu[k], 0.5),
            diff[k]
        );
    }
    Ok(())
}
