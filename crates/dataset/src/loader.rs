//! The seeded, multi-threaded loader.
//!
//! An epoch is planned up front from the seed alone: the blocks (one second of one log)
//! are shuffled, taken in windows of `shuffle_blocks` blocks, and the samples of each
//! window shuffled; batch `k` is the `k`-th run of `batch_size` samples of that order.
//! Each sample's pose shift is drawn from its own generator, seeded by (seed, epoch, log,
//! frame). So a batch depends on the seed, the epoch and the logs, never on the thread
//! count or on which worker built it.
//!
//! Workers each build whole batches (next free batch number first, at most `prefetch`
//! ahead of the consumer) and the epoch iterator hands them out in order. A block is
//! decoded once per epoch, by the first worker that needs it, and its frames are shared
//! (each frame is one sample, taken once), so decoding costs one frame per sample.

use crate::augment::{shift_snapshot, AugmentConfig, PoseShift};
use crate::blocks::BlockReaders;
use crate::dataset::Dataset;
use crate::error::{DatasetError, Result};
use crate::index::{LogIndex, WAYPOINTS};
use crate::maps::Maps;
use crate::measurements::MEASUREMENTS;
use crate::sample::{build_sample, BevInput, Sample, SampleId, SampleRenderer, Targets};
use priboot_bev::{Preset, StaticLayers, NET};
use priboot_snapshot::WorldSnapshot;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, HashMap};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::thread::JoinHandle;

/// Loader settings. [`LoaderConfig::new`] gives the defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoaderConfig {
    pub batch_size: usize,
    /// Worker threads (at least 1).
    pub threads: usize,
    pub seed: u64,
    /// Pose augmentation on (training) or off (validation).
    pub augment: bool,
    pub input: BevInput,
    /// Shift ranges and probability when `augment` is on.
    pub augmentation: AugmentConfig,
    /// BEV drawing rules.
    pub preset: Preset,
    /// Shuffle (training); off, samples come in log and frame order.
    pub shuffle: bool,
    /// Blocks (20 frames each) whose samples are shuffled together: larger mixes more,
    /// holds more decoded frames (about 10 KB each) at once.
    pub shuffle_blocks: usize,
    /// Batches built ahead of the consumer (0: two per thread).
    pub prefetch: usize,
    /// Leave out the last, short batch of an epoch.
    pub drop_last: bool,
}

impl LoaderConfig {
    /// Training defaults: 2 threads, seed 0, augmentation and shuffling on, RGB, the
    /// faithful BEV, 64-block shuffle windows.
    pub fn new(batch_size: usize) -> LoaderConfig {
        LoaderConfig {
            batch_size,
            threads: 2,
            seed: 0,
            augment: true,
            input: BevInput::Rgb,
            augmentation: AugmentConfig::default(),
            preset: Preset::Faithful,
            shuffle: true,
            shuffle_blocks: 64,
            prefetch: 0,
            drop_last: false,
        }
    }

    /// Validation defaults: no augmentation, no shuffling.
    pub fn validation(batch_size: usize) -> LoaderConfig {
        LoaderConfig {
            augment: false,
            shuffle: false,
            ..LoaderConfig::new(batch_size)
        }
    }
}

/// A batch, row-major, ready to become tensors.
#[derive(Debug, Clone, PartialEq)]
pub struct Batch {
    pub len: usize,
    pub channels: usize,
    /// 224.
    pub size: usize,
    /// [len, channels, size, size]: ImageNet-normalised RGB, or mask coverage in [0, 1].
    pub images: Vec<f32>,
    /// [len, 11].
    pub measurements: Vec<f32>,
    /// [len, 4, 2]: ego frame, x forward, y right, metres.
    pub waypoints: Vec<f32>,
    /// [len]: target speed, normalised like `measurements[0]`.
    pub speed: Vec<f32>,
    /// Which sample each row is.
    pub samples: Vec<SampleId>,
    /// The pose shift each row was drawn with.
    pub shifts: Vec<PoseShift>,
}

impl Batch {
    /// A batch of `len` rows, reusing `old`'s memory when there is one. Every value is
    /// overwritten when the rows are built.
    fn reuse(old: Option<Batch>, len: usize, channels: usize) -> Batch {
        let Some(mut b) = old else {
            return Batch::new(len, channels);
        };
        b.len = len;
        b.channels = channels;
        b.size = NET;
        b.images.resize(len * channels * NET * NET, 0.0);
        b.measurements.resize(len * MEASUREMENTS, 0.0);
        b.waypoints.resize(len * WAYPOINTS * 2, 0.0);
        b.speed.resize(len, 0.0);
        b.samples.clear();
        b.shifts.clear();
        b
    }

    fn new(len: usize, channels: usize) -> Batch {
        Batch {
            len,
            channels,
            size: NET,
            images: vec![0.0; len * channels * NET * NET],
            measurements: vec![0.0; len * MEASUREMENTS],
            waypoints: vec![0.0; len * WAYPOINTS * 2],
            speed: vec![0.0; len],
            samples: Vec::with_capacity(len),
            shifts: Vec::with_capacity(len),
        }
    }
}

struct Inner {
    dataset: Dataset,
    statics: Arc<HashMap<String, Arc<StaticLayers>>>,
    cfg: LoaderConfig,
    /// Batches handed back with [`Loader::recycle`], reused by the workers.
    pool: Mutex<Vec<Batch>>,
}

/// Batches of a dataset, epoch by epoch.
pub struct Loader {
    inner: Arc<Inner>,
}

/// One sample of the epoch's order, and which planned block it is in.
#[derive(Debug, Clone, Copy)]
struct Entry {
    unit: u32,
    id: SampleId,
}

struct Plan {
    /// (log, block) of each planned block.
    units: Vec<(u32, u32)>,
    entries: Vec<Entry>,
    batches: usize,
}

/// The decoded sample frames of one block (`None` where a frame is no sample, or taken).
type BlockFrames = Vec<Mutex<Option<WorldSnapshot>>>;

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Samples of block `b` of `log`: a range of `log.samples`.
fn block_samples(log: &LogIndex, b: usize) -> &[u32] {
    let span = &log.blocks[b];
    let lo = log.samples.partition_point(|&p| p < span.first);
    let hi = log
        .samples
        .partition_point(|&p| p < span.first + span.frames);
    &log.samples[lo..hi]
}

impl Loader {
    /// A loader over `dataset`; builds the BEV's static layers of every town its logs use
    /// (maps from `maps`).
    pub fn new(dataset: &Dataset, maps: &mut Maps, cfg: LoaderConfig) -> Result<Loader> {
        if cfg.batch_size == 0 {
            return Err(DatasetError::Config("batch size must be at least 1".into()));
        }
        if cfg.threads == 0 {
            return Err(DatasetError::Config("threads must be at least 1".into()));
        }
        if cfg.shuffle_blocks == 0 {
            return Err(DatasetError::Config(
                "shuffle_blocks must be at least 1".into(),
            ));
        }
        let a = &cfg.augmentation;
        if !(0.0..=1.0).contains(&a.probability)
            || [a.lateral_m, a.longitudinal_m, a.yaw_deg]
                .iter()
                .any(|r| !r.is_finite() || *r < 0.0)
        {
            return Err(DatasetError::Config(format!(
                "augmentation {a:?}: probability must be in [0, 1], ranges finite and non-negative"
            )));
        }
        let mut statics = HashMap::new();
        for log in dataset.logs() {
            let town = &log.header.town;
            if !statics.contains_key(town) {
                let map = maps.get(town, &log.name)?;
                statics.insert(town.clone(), Arc::new(StaticLayers::build(&map)));
            }
        }
        Ok(Loader {
            inner: Arc::new(Inner {
                dataset: dataset.clone(),
                statics: Arc::new(statics),
                cfg,
                pool: Mutex::new(Vec::new()),
            }),
        })
    }

    pub fn dataset(&self) -> &Dataset {
        &self.inner.dataset
    }

    pub fn config(&self) -> &LoaderConfig {
        &self.inner.cfg
    }

    /// Batches in an epoch.
    pub fn batches_per_epoch(&self) -> usize {
        let (n, b) = (self.inner.dataset.len(), self.inner.cfg.batch_size);
        if self.inner.cfg.drop_last {
            n / b
        } else {
            n.div_ceil(b)
        }
    }

    /// The shift sample `id` gets in `epoch` (none when augmentation is off).
    pub fn shift_of(&self, epoch: u64, id: SampleId) -> PoseShift {
        let cfg = &self.inner.cfg;
        if !cfg.augment {
            return PoseShift::NONE;
        }
        let log = &self.inner.dataset.logs()[id.log as usize];
        draw_shift(cfg, epoch, log, id.frame)
    }

    /// One sample with a given shift (for looking at it; the loader's batches do the same
    /// per row). Reads the sample's block from disk.
    pub fn sample(&self, id: SampleId, shift: PoseShift) -> Result<Sample> {
        let ds = &self.inner.dataset;
        let log = ds
            .logs()
            .get(id.log as usize)
            .ok_or_else(|| DatasetError::Config(format!("no log #{} in the dataset", id.log)))?;
        let pos = id.frame as usize;
        if log.samples.binary_search(&id.frame).is_err() {
            return Err(DatasetError::Frame {
                file: log.name.clone(),
                frame: pos as u64,
                detail: "not a sample (no 2 s of future, or no speed limit / target point)".into(),
            });
        }
        let b = log.block_of(pos).expect("samples lie in indexed blocks");
        let frames = BlockReaders::default().read_block(log, b)?;
        let frame = frames
            .into_iter()
            .nth(pos - log.blocks[b].first as usize)
            .expect("the block holds the frame");
        let mut renderer =
            SampleRenderer::new(Arc::clone(&self.inner.statics), self.inner.cfg.preset);
        Ok(build_sample(
            &mut renderer,
            log,
            id,
            frame.snapshot,
            shift,
            self.inner.cfg.input,
        ))
    }

    /// A renderer for this loader's towns and preset (e.g. to draw other views of a
    /// sample's snapshot).
    pub fn renderer(&self) -> SampleRenderer {
        SampleRenderer::new(Arc::clone(&self.inner.statics), self.inner.cfg.preset)
    }

    /// Hands a batch back for its memory to be reused by a later batch (of this or a later
    /// epoch). Optional; it saves allocating and zeroing fresh pages for every batch (tens
    /// of MB each: about a quarter of the loader's CPU time).
    pub fn recycle(&self, batch: Batch) {
        let cfg = &self.inner.cfg;
        let keep = 3 * cfg.threads + cfg.prefetch;
        let mut pool = self.inner.pool.lock().expect("pool");
        if pool.len() < keep {
            pool.push(batch);
        }
    }

    fn plan(&self, epoch: u64) -> Plan {
        let ds = &self.inner.dataset;
        let cfg = &self.inner.cfg;
        let mut units: Vec<(u32, u32)> = Vec::new();
        for (li, log) in ds.logs().iter().enumerate() {
            for b in 0..log.blocks.len() {
                if !block_samples(log, b).is_empty() {
                    units.push((li as u32, b as u32));
                }
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(splitmix(cfg.seed ^ splitmix(epoch)));
        if cfg.shuffle {
            units.shuffle(&mut rng);
        }
        let mut entries = Vec::with_capacity(ds.len());
        for (w, window) in units.chunks(cfg.shuffle_blocks).enumerate() {
            let start = entries.len();
            for (k, &(li, b)) in window.iter().enumerate() {
                let unit = (w * cfg.shuffle_blocks + k) as u32;
                let log = &ds.logs()[li as usize];
                entries.extend(block_samples(log, b as usize).iter().map(|&frame| Entry {
                    unit,
                    id: SampleId { log: li, frame },
                }));
            }
            if cfg.shuffle {
                entries[start..].shuffle(&mut rng);
            }
        }
        let batches = self.batches_per_epoch();
        Plan {
            units,
            entries,
            batches,
        }
    }

    /// The batches of epoch `epoch`, built in the background by `threads` workers.
    pub fn epoch(&self, epoch: u64) -> Epoch {
        let plan = self.plan(epoch);
        let blocks = plan.units.iter().map(|_| OnceLock::new()).collect();
        let cfg = self.inner.cfg;
        let shared = Arc::new(EpochShared {
            inner: Arc::clone(&self.inner),
            epoch,
            plan,
            blocks,
            next: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
            consumed: Mutex::new(0),
            cv: Condvar::new(),
            prefetch: if cfg.prefetch == 0 {
                2 * cfg.threads
            } else {
                cfg.prefetch
            },
        });
        let (tx, rx) = channel();
        let workers = (0..cfg.threads)
            .map(|_| {
                let sh = Arc::clone(&shared);
                let tx = tx.clone();
                std::thread::spawn(move || worker(&sh, &tx))
            })
            .collect();
        Epoch {
            shared,
            rx,
            workers,
            ready: BTreeMap::new(),
            next: 0,
            done: false,
        }
    }
}

fn draw_shift(cfg: &LoaderConfig, epoch: u64, log: &LogIndex, frame: u32) -> PoseShift {
    let s = splitmix(cfg.seed ^ splitmix(epoch ^ splitmix(log.key ^ splitmix(frame as u64))));
    PoseShift::draw(&cfg.augmentation, &mut ChaCha8Rng::seed_from_u64(s))
}

struct EpochShared {
    inner: Arc<Inner>,
    epoch: u64,
    plan: Plan,
    blocks: Vec<OnceLock<std::result::Result<BlockFrames, Arc<DatasetError>>>>,
    /// Next batch number to build.
    next: AtomicUsize,
    stop: AtomicBool,
    /// Batches handed to the consumer so far (the gate for building ahead).
    consumed: Mutex<usize>,
    cv: Condvar,
    prefetch: usize,
}

fn worker(sh: &EpochShared, tx: &Sender<(usize, Result<Batch>)>) {
    let mut renderer = SampleRenderer::new(Arc::clone(&sh.inner.statics), sh.inner.cfg.preset);
    let mut readers = BlockReaders::default();
    loop {
        if sh.stop.load(Ordering::Relaxed) {
            break;
        }
        let k = sh.next.fetch_add(1, Ordering::Relaxed);
        if k >= sh.plan.batches {
            break;
        }
        {
            let mut consumed = sh.consumed.lock().expect("gate");
            while k >= *consumed + sh.prefetch && !sh.stop.load(Ordering::Relaxed) {
                consumed = sh.cv.wait(consumed).expect("gate");
            }
        }
        if sh.stop.load(Ordering::Relaxed) {
            break;
        }
        // A panic must still answer batch k, or the consumer (and the workers gated
        // behind it) would wait for it forever.
        let built = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            build_batch(sh, k, &mut renderer, &mut readers)
        }));
        let batch = built.unwrap_or_else(|_| {
            Err(DatasetError::Config(format!(
                "loader worker panicked while building batch {k}"
            )))
        });
        let failed = batch.is_err();
        if tx.send((k, batch)).is_err() || failed {
            break;
        }
    }
}

fn decode_unit(sh: &EpochShared, unit: usize, readers: &mut BlockReaders) -> Result<BlockFrames> {
    let (li, b) = sh.plan.units[unit];
    let log = &sh.inner.dataset.logs()[li as usize];
    let frames = readers.read_block(log, b as usize)?;
    let first = log.blocks[b as usize].first;
    let wanted = block_samples(log, b as usize);
    Ok(frames
        .into_iter()
        .enumerate()
        .map(|(k, f)| {
            let pos = first + k as u32;
            // Only sample frames are kept: the rest would wait here until the epoch ends.
            Mutex::new(wanted.binary_search(&pos).is_ok().then_some(f.snapshot))
        })
        .collect())
}

fn build_batch(
    sh: &EpochShared,
    k: usize,
    renderer: &mut SampleRenderer,
    readers: &mut BlockReaders,
) -> Result<Batch> {
    let cfg = &sh.inner.cfg;
    let ds = &sh.inner.dataset;
    let b = cfg.batch_size;
    let entries = &sh.plan.entries[k * b..((k + 1) * b).min(sh.plan.entries.len())];
    let c = cfg.input.channels();
    let img = c * NET * NET;
    let old = sh.inner.pool.lock().expect("pool").pop();
    let mut batch = Batch::reuse(old, entries.len(), c);
    for (i, e) in entries.iter().enumerate() {
        let log = &ds.logs()[e.id.log as usize];
        let frames = sh.blocks[e.unit as usize]
            .get_or_init(|| decode_unit(sh, e.unit as usize, readers).map_err(Arc::new))
            .as_ref()
            .map_err(DatasetError::shared)?;
        let pos = e.id.frame as usize;
        let (_, blk) = sh.plan.units[e.unit as usize];
        let slot = pos - log.blocks[blk as usize].first as usize;
        let mut snap = frames[slot]
            .lock()
            .expect("no panics while locked")
            .take()
            .expect("each planned sample is taken once");
        let shift = if cfg.augment {
            draw_shift(cfg, sh.epoch, log, e.id.frame)
        } else {
            PoseShift::NONE
        };
        shift_snapshot(&mut snap, log, pos, &shift);
        renderer.draw(
            &log.header.town,
            &snap,
            cfg.input,
            &mut batch.images[i * img..(i + 1) * img],
        );
        let (m, w) = (MEASUREMENTS, WAYPOINTS * 2);
        Targets::of(log, pos, &shift).write(
            &mut batch.measurements[i * m..(i + 1) * m],
            &mut batch.waypoints[i * w..(i + 1) * w],
            &mut batch.speed[i],
        );
        batch.samples.push(e.id);
        batch.shifts.push(shift);
    }
    Ok(batch)
}

/// The batches of one epoch, in order. Dropping it stops the workers.
pub struct Epoch {
    shared: Arc<EpochShared>,
    rx: Receiver<(usize, Result<Batch>)>,
    workers: Vec<JoinHandle<()>>,
    ready: BTreeMap<usize, Result<Batch>>,
    next: usize,
    done: bool,
}

impl Epoch {
    /// Batches in this epoch.
    pub fn len(&self) -> usize {
        self.shared.plan.batches
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn stop(&self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        let _guard = self.shared.consumed.lock();
        self.shared.cv.notify_all();
    }
}

impl Iterator for Epoch {
    type Item = Result<Batch>;

    fn next(&mut self) -> Option<Result<Batch>> {
        if self.done || self.next >= self.shared.plan.batches {
            return None;
        }
        loop {
            if let Some(r) = self.ready.remove(&self.next) {
                self.next += 1;
                {
                    let mut consumed = self.shared.consumed.lock().expect("gate");
                    *consumed = self.next;
                    self.shared.cv.notify_all();
                }
                if r.is_err() {
                    // The first error ends the epoch.
                    self.done = true;
                    self.stop();
                }
                return Some(r);
            }
            match self.rx.recv() {
                Ok((k, r)) => {
                    self.ready.insert(k, r);
                }
                Err(_) => {
                    self.done = true;
                    return Some(Err(DatasetError::Config(format!(
                        "loader workers stopped before batch {} of {} (a worker panicked)",
                        self.next, self.shared.plan.batches
                    ))));
                }
            }
        }
    }
}

impl Drop for Epoch {
    fn drop(&mut self) {
        self.stop();
        for h in self.workers.drain(..) {
            let _ = h.join();
        }
    }
}
