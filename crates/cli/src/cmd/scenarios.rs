//! `priboot scenarios list|show`: the scenario library at a glance, and a BEV clip of one
//! scenario instance playing out, for a person to check its behaviour.
use anyhow::Context;
use clap::{Args, Subcommand};
use priboot_bev::{BevConfig, BevRenderer, Preset, RgbImage};
use priboot_routes::{read_route_file, RoutePlanner, SCENARIO_TYPES};
use priboot_sim::scenario::{is_implemented, params::documented};
use priboot_sim::{run_route_with, MapContext, RunConfig, TickObserver, TickRecord, WorldConfig};
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Args)]
pub struct ScenariosArgs {
    #[command(subcommand)]
    command: ScenariosCommand,
}

#[derive(Subcommand)]
enum ScenariosCommand {
    /// Every scenario type route files use: family, origin, parameters with defaults, and
    /// where it is implemented.
    List(ListArgs),
    /// Drive a route up to one of its scenario instances and write a BEV clip (GIF) of it.
    Show(ShowArgs),
}

#[derive(Args)]
struct ListArgs {
    /// Also print each parameter's meaning
    #[arg(long)]
    verbose: bool,
}

/// Drives ROUTES's route --route with --agent (only the named scenario acting, unless
/// --all-scenarios) and writes a GIF of the BEV from a few seconds before the trigger to a
/// few seconds after the scenario ends, with a summary of what happened.
#[derive(Args)]
struct ShowArgs {
    /// Route file (Leaderboard 2.0 or Bench2Drive XML)
    routes: PathBuf,
    /// Route id
    #[arg(long)]
    route: String,
    /// Scenario instance name, e.g. Accident_1 (see `priboot routes info`)
    #[arg(long)]
    scenario: String,
    /// Folder holding <Town>.xodr
    #[arg(long)]
    maps: PathBuf,
    /// Agent that drives
    #[arg(long, default_value = "autopilot")]
    agent: String,
    /// GIF to write
    #[arg(short, long)]
    output: PathBuf,
    /// Let the route's other scenarios act too
    #[arg(long)]
    all_scenarios: bool,
    /// Seconds of clip before the trigger
    #[arg(long, default_value_t = 4.0)]
    before_s: f64,
    /// Seconds of clip after the scenario ends
    #[arg(long, default_value_t = 3.0)]
    after_s: f64,
    /// Longest clip, seconds of game time
    #[arg(long, default_value_t = 90.0)]
    max_s: f64,
    /// Background vehicles
    #[arg(long, default_value_t = WorldConfig::default().vehicles)]
    vehicles: usize,
    /// Pedestrians
    #[arg(long, default_value_t = WorldConfig::default().walkers)]
    walkers: usize,
    /// World seed
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

pub fn run(a: ScenariosArgs) -> anyhow::Result<()> {
    match a.command {
        ScenariosCommand::List(l) => list(l),
        ScenariosCommand::Show(s) => show(s),
    }
}

fn list(a: ListArgs) -> anyhow::Result<()> {
    let mut implemented = 0;
    println!(
        "{:<42} {:<21} {:<11} {:<11} parameters (default)",
        "type", "family", "origin", "implemented"
    );
    for t in SCENARIO_TYPES.iter() {
        let Some((module, params)) = documented(t.name) else {
            continue;
        };
        let done = is_implemented(t.name);
        implemented += done as usize;
        let origin = match t.origin {
            priboot_routes::ScenarioOrigin::Leaderboard20 => "LB2.0",
            priboot_routes::ScenarioOrigin::Bench2Drive => "Bench2Drive",
        };
        let ps = params
            .iter()
            .map(|p| {
                if p.default.is_empty() {
                    format!("{} (required)", p.name)
                } else {
                    format!("{}={}", p.name, p.default)
                }
            })
            .collect::<Vec<_>>()
            .join(", ");
        let place = if done {
            format!("scenario/{module}")
        } else {
            "no".to_string()
        };
        println!(
            "{:<42} {:<21} {:<11} {:<11} {}",
            t.name,
            t.family.name(),
            origin,
            place,
            if ps.is_empty() { "-".into() } else { ps }
        );
        if a.verbose {
            for p in params {
                println!("{:>46} {}: {}", "", p.name, p.meaning);
            }
        }
    }
    println!(
        "\n{implemented} of {} types implemented (crates/sim/src/scenario/<family>)",
        SCENARIO_TYPES
            .iter()
            .filter(|t| documented(t.name).is_some())
            .count()
    );
    Ok(())
}

/// Keeps BEV frames while the named scenario is near or running.
struct ClipRecorder {
    bev: BevRenderer,
    name: String,
    trigger: [f64; 2],
    before_s: f64,
    after_s: f64,
    max_frames: usize,
    frames: Vec<RgbImage>,
    started_s: Option<f64>,
    ended_s: Option<f64>,
    events: Vec<String>,
    stop: bool,
}

impl TickObserver for ClipRecorder {
    fn on_tick(&mut self, r: &TickRecord<'_>) {
        let t = r.snapshot.time_s;
        let running = r.scenarios.iter().any(|s| s.0 == self.name);
        if running && self.started_s.is_none() {
            self.started_s = Some(t);
        }
        if !running && self.started_s.is_some() && self.ended_s.is_none() {
            self.ended_s = Some(t);
        }
        let e = &r.snapshot.ego.pose.location;
        let near = (e.x - self.trigger[0]).hypot(e.y - self.trigger[1]);
        // Before the trigger: from when the ego is about `before_s` away at its speed.
        let approaching =
            self.started_s.is_none() && near < (r.speed_mps.max(3.0) * self.before_s).max(10.0);
        let keep = approaching || running || self.ended_s.is_some_and(|x| t - x < self.after_s);
        if keep {
            for ev in r.events {
                self.events.push(format!("{t:7.2} s  {}", ev.message));
            }
            // 10 frames per second of game time.
            if r.tick % 2 == 0 {
                self.frames.push(self.bev.render_rgb(r.snapshot));
            }
        }
        if self.ended_s.is_some_and(|x| t - x >= self.after_s)
            || self.frames.len() >= self.max_frames
        {
            self.stop = true;
        }
    }
    fn wants_stop(&self) -> bool {
        self.stop
    }
}

fn show(a: ShowArgs) -> anyhow::Result<()> {
    let file =
        read_route_file(&a.routes).with_context(|| format!("reading {}", a.routes.display()))?;
    let route = file.route(&a.route).ok_or_else(|| {
        anyhow::anyhow!(
            "{}: no route with id {:?} ({} routes)",
            a.routes.display(),
            a.route,
            file.routes.len()
        )
    })?;
    let scenario = route
        .scenarios
        .iter()
        .find(|s| s.name == a.scenario)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "route {}: no scenario named {:?} (it has: {})",
                route.id,
                a.scenario,
                route
                    .scenarios
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })?;
    if !is_implemented(&scenario.scenario_type) {
        anyhow::bail!(
            "scenario {} is of type {}, which is not implemented (see `priboot scenarios list`)",
            scenario.name,
            scenario.scenario_type
        );
    }
    let mut agent = priboot_agents::by_name(&a.agent).ok_or_else(|| {
        anyhow::anyhow!(
            "unknown agent '{}' (available: {})",
            a.agent,
            priboot_agents::AGENT_NAMES.join(", ")
        )
    })?;
    let map_path = a.maps.join(format!("{}.xodr", route.town));
    let map = priboot_map::Map::from_file(&map_path)
        .with_context(|| format!("loading {}", map_path.display()))?;
    let map = Arc::new(map);
    let ctx = Arc::new(MapContext::new(Arc::clone(&map)));
    let dense = RoutePlanner::new(&*map)
        .plan(&route.keypoints)
        .with_context(|| format!("planning route {}", route.id))?;
    if !dense.is_scenario_at_route(&scenario.trigger) {
        anyhow::bail!(
            "scenario {}'s trigger point is not on the planned route (the Leaderboard would skip it)",
            scenario.name
        );
    }
    let acting: Vec<_> = if a.all_scenarios {
        dense
            .scenarios_on_route(route)
            .into_iter()
            .cloned()
            .collect()
    } else {
        vec![scenario.clone()]
    };
    let cfg = RunConfig {
        world: WorldConfig {
            seed: a.seed,
            vehicles: a.vehicles,
            walkers: a.walkers,
            ..WorldConfig::default()
        },
        ..RunConfig::default()
    };
    let mut clip = ClipRecorder {
        bev: BevRenderer::new(&map, BevConfig::new(Preset::Faithful)),
        name: scenario.name.clone(),
        trigger: [scenario.trigger.location.x, scenario.trigger.location.y],
        before_s: a.before_s,
        after_s: a.after_s,
        max_frames: (a.max_s * 10.0) as usize,
        frames: Vec::new(),
        started_s: None,
        ended_s: None,
        events: Vec::new(),
        stop: false,
    };
    eprintln!(
        "driving route {} ({:.2} km) with {} to {} ({})…",
        route.id,
        dense.length_m() / 1000.0,
        a.agent,
        scenario.name,
        scenario.scenario_type
    );
    let run = run_route_with(
        &ctx,
        &dense,
        &acting,
        &format!("RouteScenario_{}_rep0", route.id),
        0,
        agent.as_mut(),
        &cfg,
        &mut clip,
    )?;
    let outcome = run.scenarios.iter().find(|o| o.name == scenario.name);
    if let Some(err) = outcome.and_then(|o| o.error.as_ref()) {
        anyhow::bail!("{err}");
    }
    if clip.frames.is_empty() {
        anyhow::bail!(
            "the route ended ({}) before the ego reached scenario {}",
            run.record.status,
            scenario.name
        );
    }
    write_gif(&a.output, &clip.frames)
        .with_context(|| format!("writing {}", a.output.display()))?;
    let fmt = |t: Option<f64>| t.map_or("-".to_string(), |t| format!("{t:.1} s"));
    println!(
        "{} ({}): triggered {}, ended {}{}",
        scenario.name,
        scenario.scenario_type,
        fmt(clip.started_s),
        fmt(clip.ended_s),
        if outcome.is_some_and(|o| o.timed_out) {
            " (scenario timeout)"
        } else {
            ""
        }
    );
    if clip.events.is_empty() {
        println!("no infractions during the clip");
    } else {
        println!("infractions during the clip:");
        for e in &clip.events {
            println!("  {e}");
        }
    }
    println!(
        "wrote {} ({} frames, 10 per second of game time)",
        a.output.display(),
        clip.frames.len()
    );
    Ok(())
}

/// Frames at half size, 10 per second.
fn write_gif(path: &std::path::Path, frames: &[RgbImage]) -> anyhow::Result<()> {
    let (w, h) = (frames[0].width / 2, frames[0].height / 2);
    let file = std::fs::File::create(path)?;
    let mut enc = gif::Encoder::new(std::io::BufWriter::new(file), w as u16, h as u16, &[])?;
    enc.set_repeat(gif::Repeat::Infinite)?;
    let mut small = vec![0u8; w * h * 3];
    for img in frames {
        for r in 0..h {
            for c in 0..w {
                let px = img.pixel(r * 2, c * 2);
                small[(r * w + c) * 3..(r * w + c) * 3 + 3].copy_from_slice(&px);
            }
        }
        let mut frame = gif::Frame::from_rgb_speed(w as u16, h as u16, &small, 10);
        frame.delay = 10;
        enc.write_frame(&frame)?;
    }
    Ok(())
}
