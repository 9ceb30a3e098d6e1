//! A set of indexed driving logs: opening a folder or files, the split by route, and the
//! summary `priboot dataset info` prints.

use crate::error::{DatasetError, Result};
use crate::index::{index_log, LogIndex};
use crate::measurements::RoadCommand;
use crate::sample::SampleId;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// How logs are opened.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OpenOptions {
    /// Keep the intact frames of a damaged (truncated, corrupted) log and record the damage
    /// in [`LogIndex::damage`], instead of failing.
    pub keep_damaged: bool,
    /// Threads that index logs (0: the number of cores).
    pub threads: usize,
}

/// How logs are divided into training and validation. A route (one log file) goes wholly
/// to one side.
#[derive(Debug, Clone, PartialEq)]
pub enum Split {
    /// This fraction of the logs (rounded, at least one when the fraction is above 0 and
    /// there are two logs or more), picked with the seed, for validation.
    Fraction { val_fraction: f64, seed: u64 },
    /// Named routes (route id or file stem) for validation; the rest, or those of `train`
    /// when given, for training.
    Routes {
        val: Vec<String>,
        train: Option<Vec<String>>,
    },
}

/// Indexed driving logs. Cheap to clone (logs are shared).
#[derive(Debug, Clone, Default)]
pub struct Dataset {
    logs: Vec<Arc<LogIndex>>,
    /// Sample count before each log (for global sample numbers).
    offsets: Vec<usize>,
}

impl Dataset {
    /// Opens a log file, or every `.pdl` file in a folder (not its subfolders), in file-name
    /// order. Fails on the first damaged log, naming the file and frame.
    pub fn open(path: impl AsRef<Path>) -> Result<Dataset> {
        Self::open_with(&[path.as_ref()], &OpenOptions::default())
    }

    /// Opens files and folders (as [`Dataset::open`]) together.
    pub fn open_with<P: AsRef<Path>>(paths: &[P], opts: &OpenOptions) -> Result<Dataset> {
        let mut files = Vec::new();
        for p in paths {
            files.extend(list_logs(p.as_ref())?);
        }
        let seen: BTreeSet<&PathBuf> = files.iter().collect();
        if seen.len() != files.len() {
            return Err(DatasetError::Config(
                "the same log file is given twice".into(),
            ));
        }
        let threads = match opts.threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        }
        .min(files.len().max(1));
        // Logs are independent: index them on several threads, keep file order.
        let results: Vec<Mutex<Option<Result<LogIndex>>>> =
            files.iter().map(|_| Mutex::new(None)).collect();
        let next = AtomicUsize::new(0);
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(f) = files.get(i) else { break };
                    let r = index_log(f, opts.keep_damaged);
                    *results[i].lock().expect("no panics while locked") = Some(r);
                });
            }
        });
        let mut logs = Vec::with_capacity(files.len());
        for r in results {
            let r = r.into_inner().expect("no panics while locked");
            logs.push(Arc::new(r.expect("every file was indexed")?));
        }
        Ok(Dataset::from_logs(logs))
    }

    /// A dataset of already indexed logs, in this order.
    pub fn from_logs(logs: Vec<Arc<LogIndex>>) -> Dataset {
        let mut offsets = Vec::with_capacity(logs.len());
        let mut n = 0;
        for l in &logs {
            offsets.push(n);
            n += l.samples.len();
        }
        Dataset { logs, offsets }
    }

    pub fn logs(&self) -> &[Arc<LogIndex>] {
        &self.logs
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.offsets.last().copied().unwrap_or(0) + self.logs.last().map_or(0, |l| l.samples.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Sample number `i` (logs in order, frames in order).
    pub fn sample_id(&self, i: usize) -> Option<SampleId> {
        if i >= self.len() {
            return None;
        }
        let log = self.offsets.partition_point(|&o| o <= i) - 1;
        let frame = self.logs[log].samples[i - self.offsets[log]];
        Some(SampleId {
            log: log as u32,
            frame,
        })
    }

    /// Splits into (train, validation) by route.
    pub fn split(&self, split: &Split) -> Result<(Dataset, Dataset)> {
        let n = self.logs.len();
        let mut is_val = vec![false; n];
        let mut is_train = vec![true; n];
        match split {
            Split::Fraction { val_fraction, seed } => {
                if !(0.0..=1.0).contains(val_fraction) {
                    return Err(DatasetError::Config(format!(
                        "validation fraction {val_fraction} is not between 0 and 1"
                    )));
                }
                let mut k = (val_fraction * n as f64).round() as usize;
                if *val_fraction > 0.0 && n >= 2 {
                    k = k.clamp(1, n - 1);
                }
                let mut order: Vec<usize> = (0..n).collect();
                order.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(*seed));
                for &i in &order[..k] {
                    is_val[i] = true;
                    is_train[i] = false;
                }
            }
            Split::Routes { val, train } => {
                let val_idx = self.find_routes(val)?;
                for &i in &val_idx {
                    is_val[i] = true;
                    is_train[i] = false;
                }
                if let Some(train) = train {
                    is_train = vec![false; n];
                    for i in self.find_routes(train)? {
                        if is_val[i] {
                            return Err(DatasetError::Config(format!(
                                "route {} ({}) is in both the training and the validation list",
                                self.logs[i].route_name(),
                                self.logs[i].name
                            )));
                        }
                        is_train[i] = true;
                    }
                }
            }
        }
        let pick = |sel: &[bool]| {
            Dataset::from_logs(
                self.logs
                    .iter()
                    .zip(sel)
                    .filter(|(_, &s)| s)
                    .map(|(l, _)| Arc::clone(l))
                    .collect(),
            )
        };
        Ok((pick(&is_train), pick(&is_val)))
    }

    /// Log indices of named routes: a name matches a route id, a file stem or a file name.
    fn find_routes(&self, names: &[String]) -> Result<Vec<usize>> {
        let mut out = Vec::new();
        for name in names {
            let hits: Vec<usize> = (0..self.logs.len())
                .filter(|&i| {
                    let l = &self.logs[i];
                    let stem = l.path.file_stem().map(|s| s.to_string_lossy());
                    let file = l.path.file_name().map(|s| s.to_string_lossy());
                    (!l.header.route_id.is_empty() && l.header.route_id == *name)
                        || stem.as_deref() == Some(name.as_str())
                        || file.as_deref() == Some(name.as_str())
                })
                .collect();
            if hits.is_empty() {
                return Err(DatasetError::Config(format!(
                    "route {name:?} is not among the {} logs (route ids and file names)",
                    self.logs.len()
                )));
            }
            out.extend(hits);
        }
        out.sort_unstable();
        out.dedup();
        Ok(out)
    }

    /// Totals over the logs.
    pub fn stats(&self) -> Stats {
        let mut s = Stats::default();
        for l in &self.logs {
            s.routes += 1;
            s.frames += l.frames.len() as u64;
            s.samples += l.samples.len() as u64;
            s.driven_km += l.driven_m / 1000.0;
            s.duration_s += l.frames.len() as f64 / l.header.fps;
            for f in &l.frames {
                *s.commands.entry(f.command).or_insert(0) += 1;
            }
            for (k, v) in &l.events {
                *s.events.entry(k.clone()).or_insert(0) += v;
            }
            for t in l.scenario_types() {
                *s.scenarios.entry(t).or_insert(0) += 1;
            }
            *s.towns.entry(l.header.town.clone()).or_insert(0) += 1;
            s.damaged += l.damage.is_some() as u64;
        }
        s
    }
}

/// What `priboot dataset info` prints.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    pub routes: u64,
    pub frames: u64,
    pub samples: u64,
    pub driven_km: f64,
    pub duration_s: f64,
    /// Frames per command.
    pub commands: BTreeMap<RoadCommand, u64>,
    /// Recorded events by kind.
    pub events: BTreeMap<String, u64>,
    /// Scenario types from the headers, by the number of logs naming them.
    pub scenarios: BTreeMap<String, u64>,
    /// Logs per town.
    pub towns: BTreeMap<String, u64>,
    /// Logs kept with damage.
    pub damaged: u64,
}

fn list_logs(path: &Path) -> Result<Vec<PathBuf>> {
    let name = path.display().to_string();
    let io = |e: std::io::Error| DatasetError::Io {
        path: name.clone(),
        detail: e.to_string(),
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_file() {
        return Ok(vec![path.to_path_buf()]);
    }
    let mut files = Vec::new();
    for entry in std::fs::read_dir(path).map_err(io)? {
        let p = entry.map_err(io)?.path();
        if p.is_file() && p.extension().is_some_and(|e| e == "pdl") {
            files.push(p);
        }
    }
    if files.is_empty() {
        return Err(DatasetError::NoLogs { path: name });
    }
    files.sort();
    Ok(files)
}
