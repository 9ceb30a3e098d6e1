//! `priboot experiment paper`: the paper's experiment end to end. Collects expert
//! demonstrations on training routes, trains PRIBOOT and its two ablations (`torch` build),
//! evaluates them, `autopilot` and `expert` on validation routes in held-out towns, times
//! the agent step, and writes `report.md` with the paper's tables and figures.
//!
//! Every step writes into the output folder and leaves a stamp (`steps/`); a rerun skips
//! finished steps, so an interrupted run continues and a torch build can add the networks
//! to a torch-free run's folder.

mod figures;
#[cfg(feature = "torch")]
mod networks;
pub mod plan;
mod report;
mod steps;
mod timing;

use super::{collect, eval, map, routes, train};
use anyhow::{bail, Context};
use clap::{Args, FromArgMatches, Subcommand};
use plan::{Plan, Scale, Town, VARIANTS};
use priboot_agents::priboot::{ConstantPolicy, PribootAgent};
use report::{AgentResults, ReportInput};
use std::path::{Path, PathBuf};
use std::time::Instant;
use steps::Steps;

#[derive(Args)]
pub struct ExperimentArgs {
    #[command(subcommand)]
    pub what: Experiment,
}

#[derive(Subcommand)]
pub enum Experiment {
    /// The paper's experiment: demonstrations, PRIBOOT and its ablations trained, all agents
    /// evaluated in held-out towns, report with the tables and figures (resumable).
    Paper(PaperArgs),
    /// Drives a trained PRIBOOT checkpoint over a route file, like `priboot eval` does for
    /// the simulator-only agents (torch build): the results JSON for `priboot score`.
    Drive(DriveArgs),
}

#[derive(Args)]
pub struct DriveArgs {
    /// Checkpoint directory (e.g. a training run's best/)
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// Route file (Leaderboard XML)
    #[arg(long)]
    pub routes: PathBuf,
    /// Folder holding <Town>.xodr for the routes' towns
    #[arg(long)]
    pub maps: PathBuf,
    /// Results JSON to write (kept and continued if it exists)
    #[arg(short, long)]
    pub output: PathBuf,
    /// Background vehicles kept around the ego (as `priboot eval`)
    #[arg(long, default_value_t = priboot_sim::WorldConfig::default().vehicles)]
    pub vehicles: usize,
    /// Pedestrians kept around the ego (as `priboot eval`)
    #[arg(long, default_value_t = priboot_sim::WorldConfig::default().walkers)]
    pub walkers: usize,
    /// Base seed of the worlds (each route's seed derives from it and the route id)
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// cpu, cuda, cuda:N or auto
    #[arg(long, default_value = "cpu")]
    pub device: String,
    /// libtorch threads
    #[arg(long, default_value_t = 2)]
    pub threads: i32,
    /// Write per-route trajectory plots (<route_id>.png) here
    #[arg(long, value_name = "DIR")]
    pub replay: Option<PathBuf>,
}

#[derive(Args)]
pub struct PaperArgs {
    /// small: 2 CPU cores, under an hour; full: sized like the paper, for one GPU; tiny: a
    /// smoke test on generated towns
    #[arg(long, value_enum, default_value = "small")]
    pub scale: Scale,
    /// Output folder (created; finished steps in it are kept)
    #[arg(short, long, default_value = "runs/paper")]
    pub output: PathBuf,
    /// Folder with the CARLA towns' .xodr (Town01, 02, 04, 06, 07, 10HD)
    #[arg(long, default_value = "../shared/data/maps")]
    pub carla_maps: PathBuf,
    /// Routes driven in parallel by the simulator-only agents (default: the number of cores)
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Base seed of the routes and the worlds
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Training and network device (default: the scale's, cpu for small, cuda for full)
    #[arg(long)]
    pub device: Option<String>,
    /// ImageNet weights of the backbone (.pth or .safetensors, as `priboot train`'s config
    /// `backbone_weights`) for PRIBOOT and w/o aug; without them every network starts from
    /// scratch
    #[arg(long)]
    pub backbone_weights: Option<PathBuf>,
    /// libtorch threads for training and the networks
    #[arg(long, default_value_t = 2)]
    pub threads: i32,
    /// Train and evaluate only these networks (priboot, wo_aug, w_masks; comma-separated;
    /// default all); the others are reported as not run
    #[arg(long, value_delimiter = ',')]
    pub variants: Option<Vec<String>>,
}

pub fn run(a: ExperimentArgs) -> anyhow::Result<()> {
    match a.what {
        Experiment::Paper(p) => run_paper(p),
        Experiment::Drive(d) => drive(d),
    }
}

#[cfg(feature = "torch")]
fn drive(d: DriveArgs) -> anyhow::Result<()> {
    if d.threads < 1 {
        bail!("--threads must be at least 1");
    }
    priboot_model::set_threads(d.threads);
    networks::evaluate(
        &d.checkpoint,
        &d.device,
        &d.routes,
        &d.maps,
        &d.output,
        d.vehicles,
        d.walkers,
        d.seed,
        d.replay.as_deref(),
    )
}

#[cfg(not(feature = "torch"))]
fn drive(_d: DriveArgs) -> anyhow::Result<()> {
    bail!(
        "`priboot experiment drive` needs the torch build: `source <(scripts/setup_torch.sh --env)` \
         and `cargo build --release -p priboot-cli --features torch`"
    )
}

/// Parses `argv` as a subcommand's arguments, so each step runs with exactly the options
/// (and defaults) of the command the report prints.
fn parse<T: Args + FromArgMatches>(argv: &[String]) -> anyhow::Result<T> {
    let cmd = T::augment_args(clap::Command::new("priboot").no_binary_name(true));
    let m = cmd
        .try_get_matches_from(argv)
        .with_context(|| format!("building `priboot {}`", argv.join(" ")))?;
    Ok(T::from_arg_matches(&m)?)
}

fn command_line(argv: &[String]) -> String {
    let quoted: Vec<String> = argv
        .iter()
        .map(|s| {
            if s.contains(' ') {
                format!("'{s}'")
            } else {
                s.clone()
            }
        })
        .collect();
    format!("priboot {}", quoted.join(" "))
}

fn argv(parts: &[&dyn std::fmt::Display]) -> Vec<String> {
    parts.iter().map(|p| p.to_string()).collect()
}

/// The paths of one experiment folder.
struct Layout {
    out: PathBuf,
}

impl Layout {
    fn maps(&self) -> PathBuf {
        self.out.join("maps")
    }
    fn map(&self, town: &str) -> PathBuf {
        self.maps().join(format!("{town}.xodr"))
    }
    fn routes(&self, split: &str, town: &str) -> PathBuf {
        self.out.join("routes").join(format!("{split}_{town}.xml"))
    }
    fn data(&self, town: &str) -> PathBuf {
        self.out.join("data").join(town)
    }
    fn results(&self, agent: &str, town: &str) -> PathBuf {
        self.out
            .join("eval")
            .join(agent)
            .join(format!("{town}.json"))
    }
    fn eval_logs(&self, agent: &str, town: &str) -> PathBuf {
        self.out
            .join("eval")
            .join(agent)
            .join(format!("logs_{town}"))
    }
    fn train(&self, variant: &str) -> PathBuf {
        self.out.join("train").join(variant)
    }
    fn train_config(&self, variant: &str) -> PathBuf {
        self.out.join("train").join(format!("{variant}.json"))
    }
}

fn run_paper(a: PaperArgs) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let plan = Plan::new(a.scale);
    let device = a
        .device
        .clone()
        .unwrap_or_else(|| plan.training.device.to_string());
    let l = Layout {
        out: a.output.clone(),
    };
    for d in ["maps", "routes", "data", "eval", "train"] {
        let p = l.out.join(d);
        std::fs::create_dir_all(&p).with_context(|| format!("creating {}", p.display()))?;
    }
    let mut steps = Steps::new(&l.out.join("steps"))?;
    let jobs: Vec<String> = a
        .jobs
        .map(|j| vec!["--jobs".to_string(), j.to_string()])
        .unwrap_or_default();
    let traffic = argv(&[&"--vehicles", &plan.vehicles, &"--walkers", &plan.walkers]);

    // 1. Maps: the CARLA towns linked in, the generated ones made.
    let all_towns: Vec<&Town> = plan.train_towns.iter().chain(&plan.val_towns).collect();
    for town in &all_towns {
        let dest = l.map(&town.name);
        match &town.generated {
            Some((size, seed)) => {
                let av = argv(&[&"--size", size, &"--seed", seed, &"-o", &dest.display()]);
                let full: Vec<String> = ["map".to_string(), "generate".to_string()]
                    .into_iter()
                    .chain(av.clone())
                    .collect();
                steps.run(&format!("map-{}", town.name), &command_line(&full), || {
                    map::generate::run(parse(&av)?)
                })?;
            }
            None => {
                let src = a.carla_maps.join(format!("{}.xodr", town.name));
                let cmd = format!("ln -s {} {}", src.display(), dest.display());
                steps.run(&format!("map-{}", town.name), &cmd, || {
                    link_map(&src, &dest)
                })?;
            }
        }
    }

    // 2. Routes per town and split; validation ids count up across the held-out towns
    // (0-9 at full scale), training ids from 1000.
    for (split, towns, spec, base) in [
        ("train", &plan.train_towns, &plan.train_routes, 1000u64),
        ("val", &plan.val_towns, &plan.val_routes, 0u64),
    ] {
        for (i, town) in towns.iter().enumerate() {
            let out = l.routes(split, &town.name);
            let first_id = base + (i * spec.per_town) as u64;
            let seed = a.seed + 100 * (i as u64) + if split == "val" { 50 } else { 0 };
            let mut av = argv(&[
                &"--map",
                &l.map(&town.name).display(),
                &"--count",
                &spec.per_town,
                &"--length",
                &spec.length,
                &"--seed",
                &seed,
                &"--first-id",
                &first_id,
            ]);
            if spec.scenarios {
                av.push("--scenarios".into());
            }
            av.extend(argv(&[&"-o", &out.display()]));
            let full: Vec<String> = ["routes".to_string(), "generate".to_string()]
                .into_iter()
                .chain(av.clone())
                .collect();
            steps.run(
                &format!("routes-{split}-{}", town.name),
                &command_line(&full),
                || routes::generate::run(parse(&av)?),
            )?;
        }
    }

    // 3. Expert demonstrations on the training routes.
    for town in &plan.train_towns {
        let out = l.data(&town.name);
        let mut av = argv(&[
            &"collect",
            &"--routes",
            &l.routes("train", &town.name).display(),
            &"--maps",
            &l.maps().display(),
            &"--agent",
            &"expert",
            &"-o",
            &out.display(),
            &"--seed",
            &a.seed,
        ]);
        av.extend(traffic.clone());
        av.extend(jobs.clone());
        if out.join("results.json").exists() {
            av.push("--resume".into());
        }
        steps.run(
            &format!("collect-{}", town.name),
            &command_line(&av),
            || collect::run(parse(&av[1..])?),
        )?;
    }

    // 4. The baselines on the validation routes (the expert also keeps its driving logs:
    // the run-time table replays them).
    let mut agents: Vec<AgentResults> = Vec::new();
    for &agent in &plan.baselines {
        let mut files = Vec::new();
        for town in &plan.val_towns {
            let out = l.results(agent, &town.name);
            std::fs::create_dir_all(out.parent().expect("eval/<agent>/"))
                .with_context(|| format!("creating {}", out.display()))?;
            let mut av = argv(&[
                &"eval",
                &"--routes",
                &l.routes("val", &town.name).display(),
                &"--maps",
                &l.maps().display(),
                &"--agent",
                &agent,
                &"-o",
                &out.display(),
                &"--seed",
                &a.seed,
            ]);
            av.extend(traffic.clone());
            av.extend(jobs.clone());
            if agent == "expert" {
                av.extend(argv(&[
                    &"--log-dir",
                    &l.eval_logs(agent, &town.name).display(),
                ]));
            }
            if out.exists() {
                av.push("--resume".into());
            }
            steps.run(
                &format!("eval-{agent}-{}", town.name),
                &command_line(&av),
                || eval::run(parse(&av[1..])?),
            )?;
            files.push((town.name.clone(), out));
        }
        agents.push(AgentResults {
            label: agent.to_string(),
            files,
            missing: None,
        });
    }

    // 5. The networks: trained, then evaluated in closed loop (torch build only).
    let no_torch = (!cfg!(feature = "torch")).then(|| {
        "this priboot was built without the `torch` feature. To add them to this folder \
         (finished steps are kept): `source <(scripts/setup_torch.sh --env) && cargo build \
         --release -p priboot-cli --features torch`, then rerun the same command with that \
         binary."
            .to_string()
    });
    let mut curves = Vec::new();
    let mut policies_to_time: Vec<Box<dyn timing::TimedStep>> = vec![Box::new(timing::Timed {
        label: "PRIBOOT rules on a constant policy (no network)".into(),
        network: false,
        agent: PribootAgent::new(ConstantPolicy::straight(4.0)),
    })];
    // Each network is evaluated right after its training, so a run cut short (the hour on
    // two cores) has PRIBOOT's scores before the ablations'.
    if let Some(sel) = &a.variants {
        if let Some(bad) = sel
            .iter()
            .find(|s| !VARIANTS.iter().any(|v| v.id == s.as_str()))
        {
            bail!("--variants: unknown network {bad:?} (priboot, wo_aug, w_masks)");
        }
    }
    for v in VARIANTS {
        if let Some(sel) = &a.variants {
            if !sel.iter().any(|s| s == v.id) {
                let files = plan
                    .val_towns
                    .iter()
                    .map(|t| (t.name.clone(), l.results(v.id, &t.name)))
                    .collect();
                agents.push(AgentResults {
                    label: v.label.to_string(),
                    files,
                    missing: Some("not run (left out with --variants)".to_string()),
                });
                continue;
            }
        }
        let cfg_path = l.train_config(v.id);
        let cfg = plan.train_config(&v, a.backbone_weights.as_deref());
        std::fs::write(&cfg_path, serde_json::to_string_pretty(&cfg)? + "\n")
            .with_context(|| format!("writing {}", cfg_path.display()))?;
        let run_dir = l.train(v.id);
        let mut av = vec!["train".to_string()];
        for town in &plan.train_towns {
            av.extend(argv(&[&"--data", &l.data(&town.name).display()]));
        }
        av.extend(argv(&[
            &"--config",
            &cfg_path.display(),
            &"-o",
            &run_dir.display(),
            &"--maps",
            &l.maps().display(),
            &"--device",
            &device,
            &"--val-fraction",
            &plan.training.val_fraction,
            &"--threads",
            &a.threads,
        ]));
        if !v.augment {
            av.push("--no-augment".into());
        }
        if run_dir.join("last").join("state.json").exists() {
            av.push("--resume".into());
        }
        let name = format!("train-{}", v.id);
        if no_torch.is_some() && !steps.done(&name) {
            steps.not_run(
                &name,
                &command_line(&av),
                "no torch build (see the top of the report)",
            );
        }
        let mut checkpoint = None;
        if no_torch.is_none() || steps.done(&name) {
            steps.run(&name, &command_line(&av), || train::run(parse(&av[1..])?))?;
            checkpoint = Some(run_dir.join("best"));
        }
        let csv = run_dir.join("curves.csv");
        if csv.exists() {
            curves.push((v.label.to_string(), csv));
        }
        let files: Vec<(String, PathBuf)> = plan
            .val_towns
            .iter()
            .map(|t| (t.name.clone(), l.results(v.id, &t.name)))
            .collect();
        let missing = match (&no_torch, checkpoint) {
            (Some(_), _) => {
                Some("not trained: no torch build (see the top of the report)".to_string())
            }
            (None, None) => Some("not trained".to_string()),
            (None, Some(ckpt)) => evaluate_network(
                &mut steps,
                &v,
                &ckpt,
                &files,
                &l,
                &plan,
                &a,
                &device,
                &mut policies_to_time,
            )?,
        };
        agents.push(AgentResults {
            label: v.label.to_string(),
            files,
            missing,
        });
    }

    // 6. The run-time table, on the expert's first validation log.
    // Its own step once networks are there, so a torch-free run's table does not hide them.
    let timing_step = if policies_to_time.len() > 1 {
        "timing-networks"
    } else {
        "timing"
    };
    let timing_path = l.out.join(format!("{timing_step}.json"));
    let timing_log = first_log(&l.eval_logs("expert", &plan.val_towns[0].name));
    let timing = match timing_log {
        Some(log) => {
            let cmd = format!(
                "priboot experiment paper (step {timing_step}: {} frames of {})",
                plan.timing_frames,
                log.display()
            );
            steps.run(timing_step, &cmd, || {
                let t =
                    timing::measure(&log, &l.maps(), plan.timing_frames, &mut policies_to_time)?;
                std::fs::write(
                    &timing_path,
                    serde_json::to_string_pretty(&t.to_json())? + "\n",
                )
                .with_context(|| format!("writing {}", timing_path.display()))
            })?;
            let text = std::fs::read_to_string(&timing_path)
                .with_context(|| format!("reading {}", timing_path.display()))?;
            let v: serde_json::Value =
                serde_json::from_str(&text).with_context(|| timing_path.display().to_string())?;
            Some(timing::Timing::from_json(&v).with_context(|| {
                format!(
                    "{}: not a timing file (delete it and its stamp in steps/)",
                    timing_path.display()
                )
            })?)
        }
        None => None,
    };

    // 7. The report (always redrawn: it only reads the files above).
    let mut command = format!(
        "priboot experiment paper --scale {} -o {}",
        plan.scale.name(),
        l.out.display()
    );
    if let Some(w) = &a.backbone_weights {
        command.push_str(&format!(" --backbone-weights {}", w.display()));
    }
    if let Some(v) = &a.variants {
        command.push_str(&format!(" --variants {}", v.join(",")));
    }
    let md = report::write(&ReportInput {
        plan: &plan,
        command,
        out: &l.out,
        steps: &steps.records,
        no_networks: no_torch,
        agents,
        curves,
        timing,
        total_seconds: t0.elapsed().as_secs_f64(),
    })?;
    let _ = md;
    println!(
        "experiment done in {:.0} s: {}",
        t0.elapsed().as_secs_f64(),
        l.out.join("report.md").display()
    );
    Ok(())
}

fn link_map(src: &Path, dest: &Path) -> anyhow::Result<()> {
    if !src.is_file() {
        bail!(
            "{} not found: give the folder of the CARLA towns with --carla-maps",
            src.display()
        );
    }
    let abs = src
        .canonicalize()
        .with_context(|| format!("resolving {}", src.display()))?;
    if dest.symlink_metadata().is_ok() {
        std::fs::remove_file(dest).with_context(|| format!("replacing {}", dest.display()))?;
    }
    // A link, not a copy: the real towns stay where they are.
    std::os::unix::fs::symlink(&abs, dest)
        .with_context(|| format!("linking {} to {}", dest.display(), abs.display()))
}

/// The first `.pdl` of a folder by name.
fn first_log(dir: &Path) -> Option<PathBuf> {
    let mut logs: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "pdl"))
        .collect();
    logs.sort();
    logs.into_iter().next()
}

/// Evaluates a trained variant on the validation routes; `Some(why)` when it cannot drive.
#[cfg(feature = "torch")]
#[allow(clippy::too_many_arguments)]
fn evaluate_network(
    steps: &mut Steps,
    v: &plan::Variant,
    checkpoint: &Path,
    files: &[(String, PathBuf)],
    l: &Layout,
    plan: &Plan,
    a: &PaperArgs,
    device: &str,
    to_time: &mut Vec<Box<dyn timing::TimedStep>>,
) -> anyhow::Result<Option<String>> {
    let policy = match networks::load(checkpoint, device, a.threads) {
        Ok(p) => p,
        Err(e) => {
            return Ok(Some(format!(
                "the agent cannot drive this checkpoint: {e:#}"
            )))
        }
    };
    to_time.push(Box::new(timing::Timed {
        label: v.label.to_string(),
        network: true,
        agent: PribootAgent::new(policy),
    }));
    for (town, out) in files {
        std::fs::create_dir_all(out.parent().expect("eval/<variant>/"))
            .with_context(|| format!("creating {}", out.display()))?;
        let routes = l.routes("val", town);
        let cmd = format!(
            "priboot experiment paper (step eval-{}-{town}: the PRIBOOT agent on {} driving {} \
             with {} vehicles, {} walkers, seed {}, lb2.0 criteria, as `priboot eval`)",
            v.id,
            checkpoint.display(),
            routes.display(),
            plan.vehicles,
            plan.walkers,
            a.seed
        );
        steps.run(&format!("eval-{}-{town}", v.id), &cmd, || {
            networks::evaluate(
                checkpoint,
                device,
                &routes,
                &l.maps(),
                out,
                plan.vehicles,
                plan.walkers,
                a.seed,
                None,
            )
        })?;
    }
    Ok(None)
}

#[cfg(not(feature = "torch"))]
#[allow(clippy::too_many_arguments)]
fn evaluate_network(
    _steps: &mut Steps,
    _v: &plan::Variant,
    _checkpoint: &Path,
    _files: &[(String, PathBuf)],
    _l: &Layout,
    _plan: &Plan,
    _a: &PaperArgs,
    _device: &str,
    _to_time: &mut Vec<Box<dyn timing::TimedStep>>,
) -> anyhow::Result<Option<String>> {
    Ok(Some("needs the torch build".into()))
}
