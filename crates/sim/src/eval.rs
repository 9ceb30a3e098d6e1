//! A Leaderboard 2.0 evaluation of a route file: every selected route × repetition driven
//! in its own seeded world, in parallel, with checkpoint / resume of the results JSON.

use crate::agent::AgentFactory;
use crate::record::LogRecorder;
use crate::replay;
use crate::runner::{run_route_with, NoObserver, RouteRun, RunConfig, TickObserver};
use crate::scenario::SkippedScenario;
use crate::scenario_stats::{self, ScenarioResult};
use crate::world::MapContext;
use priboot_map::Map;
use priboot_routes::{DenseRoute, Route, RouteFile, RoutePlanner, ScenarioConfig};
use priboot_scoring::results::{InfractionLists, RouteMeta, RouteRecord, RouteScores};
use priboot_scoring::{load_results, write_results, Evaluation, ResultsFile, ScoringRules};
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};

/// Why an evaluation could not run.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error("bad --routes-subset '{0}': expected ids and ranges such as 0-9,12")]
    Subset(String),
    #[error("map {file}: {source}")]
    Map {
        file: PathBuf,
        #[source]
        source: priboot_map::MapError,
    },
    #[error("no map for town {town} (route {route}): {file} does not exist")]
    MissingMap {
        town: String,
        route: String,
        file: PathBuf,
    },
    #[error("no route of the file is selected")]
    NothingSelected,
    #[error(transparent)]
    Scoring(#[from] priboot_scoring::ScoringError),
    #[error("replay output: {0}")]
    Replay(String),
}

/// Evaluation settings.
#[derive(Clone, Debug)]
pub struct EvalOptions {
    pub maps_dir: PathBuf,
    pub jobs: usize,
    pub repetitions: u32,
    /// Route ids to run (`--routes-subset`), all when `None`.
    pub subset: Option<Vec<String>>,
    /// Routes whose town has no map in `maps_dir` are left out (and listed) instead of
    /// failing the evaluation.
    pub skip_missing_maps: bool,
    /// Base seed: each route's world seed derives from it and the route id.
    pub seed: u64,
    pub run: RunConfig,
    /// Results JSON, rewritten after every route.
    pub output: PathBuf,
    /// Keep the routes already recorded in `output` and run only the others.
    pub resume: bool,
    /// Per-route replay files (trajectory PNG, BEV GIF).
    pub replay_dir: Option<PathBuf>,
    /// With a replay dir: write the BEV GIF too (slow: it renders the BEV).
    pub replay_gif: bool,
    /// Write one driving log (`<route_id>.pdl`) per route here (`priboot collect`).
    pub log_dir: Option<PathBuf>,
}

/// One planned run: a route of the file and a repetition.
#[derive(Clone, Debug)]
pub struct EvalItem {
    /// Position in the evaluation (LB's `index`).
    pub index: usize,
    pub route: Route,
    pub repetition: u32,
    pub route_id: String,
}

/// Reported to the caller after each finished route.
#[derive(Clone, Debug)]
pub struct RouteDone {
    pub item: usize,
    pub route_id: String,
    pub record: RouteRecord,
    pub km_driven: f64,
    /// Scenario instances of the route that did not act, with why (type not implemented,
    /// bad parameters, setup failed on this map, trigger point not on the route).
    pub skipped_scenarios: Vec<SkippedScenario>,
    /// The driving log written for this route (with `log_dir`): its result.
    pub log: Option<Result<LogWritten, String>>,
    /// How each acting scenario instance went.
    pub scenarios: Vec<ScenarioResult>,
}

/// A driving log written by the evaluation.
#[derive(Clone, Debug)]
pub struct LogWritten {
    pub path: PathBuf,
    pub frames: u64,
    pub bytes: u64,
}

/// What one planned route produced: its record, the run (absent when it crashed), the
/// scenario instances that did not act, and its driving log when one was asked for.
type ItemResult = (
    RouteRecord,
    Option<RouteRun>,
    Vec<SkippedScenario>,
    Option<Result<LogWritten, String>>,
);

/// Runs one planned route: its on-route scenarios acting, a driving log when asked for.
fn run_item(
    ctx: &Arc<MapContext>,
    route: &DenseRoute,
    item: &EvalItem,
    agent: &mut dyn crate::agent::Agent,
    cfg: &RunConfig,
    opts: &EvalOptions,
) -> ItemResult {
    // LB drops scenarios whose trigger is off the route (with a warning); we report them.
    let on_route = route.scenarios_on_route(&item.route);
    let mut skipped: Vec<SkippedScenario> = item
        .route
        .scenarios
        .iter()
        .filter(|s| !on_route.iter().any(|k| std::ptr::eq(*k, *s)))
        .map(|s| SkippedScenario {
            name: s.name.clone(),
            scenario_type: s.scenario_type.clone(),
            reason: "trigger point not on the route".to_string(),
        })
        .collect();
    let configs: Vec<ScenarioConfig> = on_route.into_iter().cloned().collect();
    let mut recorder = match &opts.log_dir {
        None => None,
        Some(dir) => {
            let path = dir.join(format!("{}.pdl", item.route_id));
            match LogRecorder::create(
                &path,
                &item.route.town,
                &item.route.id,
                agent.name(),
                &route.points,
                &configs,
            ) {
                Ok(r) => Some(Ok(r)),
                Err(e) => Some(Err(e.to_string())),
            }
        }
    };
    let result = {
        let observer: &mut dyn TickObserver = match recorder.as_mut() {
            Some(Ok(r)) => r,
            _ => &mut NoObserver,
        };
        run_route_with(
            ctx,
            route,
            &configs,
            &item.route_id,
            item.index as i64,
            agent,
            cfg,
            observer,
        )
    };
    let log = recorder.map(|r| {
        r.and_then(|r| {
            let path = r.path().to_path_buf();
            r.finish()
                .map(|(frames, bytes)| LogWritten {
                    path,
                    frames,
                    bytes,
                })
                .map_err(|e| e.to_string())
        })
    });
    match result {
        Ok(run) => {
            skipped.extend(run.skipped.iter().cloned());
            skipped.extend(run.scenarios.iter().filter_map(|o| {
                o.error.as_ref().map(|e| SkippedScenario {
                    name: o.name.clone(),
                    scenario_type: o.scenario_type.clone(),
                    reason: e.clone(),
                })
            }));
            (run.record.clone(), Some(run), skipped, log)
        }
        Err(e) => (
            failed_record(item, &format!("Simulation crashed ({e})")),
            None,
            skipped,
            log,
        ),
    }
}

/// The evaluation's result.
#[derive(Clone, Debug)]
pub struct EvalOutput {
    pub results: ResultsFile,
    pub evaluation: Evaluation,
    /// Routes left out for lack of a map, by route id and town.
    pub missing_maps: Vec<(String, String)>,
    /// Routes kept from the resumed file.
    pub resumed: usize,
    /// (route id, skipped instance), sorted.
    pub skipped_scenarios: Vec<(String, SkippedScenario)>,
    /// Driving logs written this run (with `log_dir`), in completion order.
    pub logs: Vec<Result<LogWritten, String>>,
    /// Every acting scenario instance of the routes run now (not the resumed ones), by
    /// route id in evaluation order.
    pub scenarios: Vec<(String, ScenarioResult)>,
}

/// Parses `0-9,12` into the ids "0".."9", "12" (non-numeric single ids are kept as text).
pub fn parse_subset(s: &str) -> Result<Vec<String>, EvalError> {
    let mut out = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        if let Some((a, b)) = part.split_once('-') {
            let (a, b): (u64, u64) = match (a.trim().parse(), b.trim().parse()) {
                (Ok(a), Ok(b)) if a <= b => (a, b),
                _ => return Err(EvalError::Subset(s.to_string())),
            };
            out.extend((a..=b).map(|i| i.to_string()));
        } else {
            out.push(part.to_string());
        }
    }
    if out.is_empty() {
        return Err(EvalError::Subset(s.to_string()));
    }
    Ok(out)
}

/// The runs of an evaluation, in the Leaderboard's order (routes, then repetitions).
pub fn plan_items(file: &RouteFile, subset: Option<&[String]>, repetitions: u32) -> Vec<EvalItem> {
    let keep: Option<HashSet<&str>> = subset.map(|s| s.iter().map(String::as_str).collect());
    let mut items = Vec::new();
    for r in &file.routes {
        if keep.as_ref().is_some_and(|k| !k.contains(r.id.as_str())) {
            continue;
        }
        for rep in 0..repetitions.max(1) {
            items.push(EvalItem {
                index: items.len(),
                route: r.clone(),
                repetition: rep,
                route_id: format!("RouteScenario_{}_rep{}", r.id, rep),
            });
        }
    }
    items
}

/// FNV-1a of the route id, mixed with the base seed: a world seed independent of the
/// order and number of workers.
pub fn route_seed(base: u64, route_id: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ base.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    for b in route_id.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// A record for a route that could not be driven (LB writes such failures too).
fn failed_record(item: &EvalItem, message: &str) -> RouteRecord {
    RouteRecord {
        index: Some(item.index as i64),
        route_id: item.route_id.clone(),
        scenario_name: None,
        weather_id: None,
        save_name: None,
        status: format!("Failed - {message}"),
        num_infractions: 0,
        infractions: InfractionLists::default(),
        scores: RouteScores {
            score_route: 0.0,
            score_penalty: 1.0,
            score_composed: 0.0,
        },
        meta: RouteMeta {
            route_length: 0.0,
            duration_game: 0.0,
            duration_system: 0.0,
        },
        town_name: None,
    }
}

/// Runs the evaluation. `on_done` is called (on the calling thread) after every route.
pub fn evaluate(
    file: &RouteFile,
    opts: &EvalOptions,
    factory: &AgentFactory<'_>,
    mut on_done: impl FnMut(&RouteDone, usize, usize),
) -> Result<EvalOutput, EvalError> {
    let items = plan_items(file, opts.subset.as_deref(), opts.repetitions);
    if items.is_empty() {
        return Err(EvalError::NothingSelected);
    }
    // Maps, per town, loaded once.
    let mut maps: BTreeMap<String, Arc<MapContext>> = BTreeMap::new();
    let mut missing = Vec::new();
    let mut runnable = Vec::new();
    for it in &items {
        let town = &it.route.town;
        if !maps.contains_key(town) {
            let path = opts.maps_dir.join(format!("{town}.xodr"));
            if !path.exists() {
                if opts.skip_missing_maps {
                    missing.push((it.route_id.clone(), town.clone()));
                    continue;
                }
                return Err(EvalError::MissingMap {
                    town: town.clone(),
                    route: it.route.id.clone(),
                    file: path,
                });
            }
            let map = Map::from_file(&path).map_err(|source| EvalError::Map {
                file: path.clone(),
                source,
            })?;
            maps.insert(town.clone(), Arc::new(MapContext::new(Arc::new(map))));
        }
        runnable.push(it.clone());
    }
    if runnable.is_empty() {
        return Err(EvalError::NothingSelected);
    }
    // Plan every route once (repetitions share it), per town.
    let mut dense: BTreeMap<String, Result<DenseRoute, String>> = BTreeMap::new();
    for (town, ctx) in &maps {
        let planner = RoutePlanner::new(&*ctx.map);
        for it in runnable.iter().filter(|i| &i.route.town == town) {
            dense
                .entry(it.route.id.clone())
                .or_insert_with(|| planner.plan(&it.route.keypoints).map_err(|e| e.to_string()));
        }
    }

    // Resume: records already in the output file are kept, their routes not re-run.
    let mut kept: BTreeMap<String, RouteRecord> = BTreeMap::new();
    if opts.resume && opts.output.exists() {
        let loaded = load_results(&opts.output)?;
        for r in loaded.results.checkpoint.records {
            kept.insert(r.route_id.clone(), r);
        }
    }
    let resumed = runnable
        .iter()
        .filter(|i| kept.contains_key(&i.route_id))
        .count();
    let todo: Vec<&EvalItem> = runnable
        .iter()
        .filter(|i| !kept.contains_key(&i.route_id))
        .collect();
    let total = runnable.len();
    let mut records: Vec<Option<RouteRecord>> = runnable
        .iter()
        .map(|i| kept.get(&i.route_id).cloned())
        .collect();
    let pos_of: BTreeMap<usize, usize> = runnable
        .iter()
        .enumerate()
        .map(|(p, i)| (i.index, p))
        .collect();
    let mut skipped_all = Vec::new();
    let mut logs = Vec::new();
    let mut scenario_results = Vec::new();

    let next = AtomicUsize::new(0);
    let jobs = opts.jobs.max(1).min(todo.len().max(1));
    let (tx, rx) = mpsc::channel::<(usize, RouteDone, Option<RouteRun>)>();
    let mut write_error = None;
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let (todo, maps, dense, next) = (&todo, &maps, &dense, &next);
            scope.spawn(move || {
                let mut agent = factory();
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = todo.get(k) else { break };
                    let ctx = &maps[&item.route.town];
                    let mut cfg = opts.run.clone();
                    cfg.world.seed = route_seed(opts.seed, &item.route_id);
                    if opts.replay_dir.is_some() {
                        cfg.record_trajectory = true;
                        if opts.replay_gif {
                            cfg.gif_every = 10;
                        }
                    }
                    let (record, run, skipped, log) = match &dense[&item.route.id] {
                        Err(e) => (
                            failed_record(item, &format!("Simulation crashed ({e})")),
                            None,
                            Vec::new(),
                            None,
                        ),
                        Ok(route) => run_item(ctx, route, item, agent.as_mut(), &cfg, opts),
                    };
                    let km = record.meta.route_length / 1000.0 * record.scores.score_route / 100.0;
                    let done = RouteDone {
                        item: item.index,
                        route_id: item.route_id.clone(),
                        record,
                        km_driven: km,
                        skipped_scenarios: skipped,
                        log,
                        scenarios: run
                            .as_ref()
                            .map(|r| scenario_stats::judge(&r.scenarios, &r.infractions))
                            .unwrap_or_default(),
                    };
                    if tx.send((item.index, done, run)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        let mut finished = resumed;
        for (index, done, run) in rx {
            finished += 1;
            let p = pos_of[&index];
            records[p] = Some(done.record.clone());
            for sk in &done.skipped_scenarios {
                skipped_all.push((done.route_id.clone(), sk.clone()));
            }
            if let Some(l) = &done.log {
                logs.push(l.clone());
            }
            for r in &done.scenarios {
                scenario_results.push((index, done.route_id.clone(), r.clone()));
            }
            if let (Some(dir), Some(run), Ok(route)) = (
                &opts.replay_dir,
                run.as_ref(),
                &dense[&runnable[p].route.id],
            ) {
                let ctx = &maps[&runnable[p].route.town];
                if let Err(e) = replay::write_replay(dir, &done.route_id, ctx, route, run) {
                    write_error.get_or_insert(EvalError::Replay(e));
                }
            }
            // Checkpoint: the results so far, in evaluation order.
            let (_, results) = results_of(&records, total as u64);
            if let Err(e) = write_results(&opts.output, &results) {
                write_error.get_or_insert(EvalError::Scoring(e));
            }
            on_done(&done, finished, total);
        }
    });
    if let Some(e) = write_error {
        return Err(e);
    }
    let (evaluation, results) = results_of(&records, total as u64);
    write_results(&opts.output, &results)?;
    skipped_all.sort_by(|a, b| (&a.0, &a.1.name).cmp(&(&b.0, &b.1.name)));
    Ok(EvalOutput {
        results,
        evaluation,
        missing_maps: missing,
        resumed,
        skipped_scenarios: skipped_all,
        logs,
        scenarios: {
            // Evaluation order, whatever order the workers finished in.
            scenario_results.sort_by_key(|(index, _, _)| *index);
            scenario_results
                .into_iter()
                .map(|(_, id, r)| (id, r))
                .collect()
        },
    })
}

fn results_of(records: &[Option<RouteRecord>], planned: u64) -> (Evaluation, ResultsFile) {
    let evaluation = Evaluation {
        files: Vec::new(),
        layouts: Vec::new(),
        records: records.iter().flatten().cloned().collect(),
        planned_routes: planned,
        duplicates_dropped: 0,
        sensors: Some(Vec::new()),
    };
    let results = evaluation.to_results_file(ScoringRules::default());
    (evaluation, results)
}

/// The default maps folder next to a route file's data folder, if it exists.
pub fn default_maps_dir(routes_file: &Path) -> Option<PathBuf> {
    let d = routes_file.parent()?.parent()?.join("maps");
    d.is_dir().then_some(d)
}
