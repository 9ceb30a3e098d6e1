//! Determinism, epoch coverage and the split by route.
mod common;

use priboot_dataset::{Batch, Dataset, Loader, LoaderConfig, SampleId, Split};
use std::collections::BTreeSet;

fn four_logs(name: &str) -> Dataset {
    let dir = common::temp_dir(name);
    for (i, phase) in [0.0, 1.5, 3.0, 4.5].iter().enumerate() {
        common::write_log(&dir, &i.to_string(), 50 + 10 * i, *phase);
    }
    Dataset::open(&dir).expect("open")
}

fn run(ds: &Dataset, cfg: LoaderConfig, epoch: u64) -> Vec<Batch> {
    let loader = Loader::new(ds, &mut common::maps(), cfg).unwrap();
    loader.epoch(epoch).map(|b| b.unwrap()).collect()
}

#[test]
fn batches_depend_on_the_seed_not_on_the_threads() {
    let ds = four_logs("determinism");
    // 10 + 20 + 30 + 40 samples.
    assert_eq!(ds.len(), 100);
    let mut cfg = LoaderConfig::new(7);
    cfg.shuffle_blocks = 2;
    cfg.threads = 1;
    let one = run(&ds, cfg, 3);
    cfg.threads = 3;
    cfg.prefetch = 1;
    let three = run(&ds, cfg, 3);
    // Reused batch memory (handed back after each batch) changes nothing.
    let loader = Loader::new(&ds, &mut common::maps(), cfg).unwrap();
    let mut recycled = Vec::new();
    for b in loader.epoch(3) {
        let b = b.unwrap();
        recycled.push(b.clone());
        loader.recycle(b);
    }
    assert_eq!(one, recycled, "recycled buffers");
    assert_eq!(one.len(), 15);
    assert_eq!(one, three, "same seed, 1 vs 3 threads");
    // Every sample once per epoch; the last batch is short.
    let ids: Vec<SampleId> = one.iter().flat_map(|b| b.samples.clone()).collect();
    let set: BTreeSet<SampleId> = ids.iter().copied().collect();
    assert_eq!((ids.len(), set.len()), (100, 100));
    assert_eq!(one.last().unwrap().len, 2);
    // Shuffled, and some rows shifted (each component with probability 0.5).
    let sorted: Vec<SampleId> = set.into_iter().collect();
    assert_ne!(ids, sorted);
    let shifted = one
        .iter()
        .flat_map(|b| &b.shifts)
        .filter(|s| !s.is_none())
        .count();
    assert!(
        (70..=100).contains(&shifted),
        "{shifted} of 100 rows shifted"
    );
    // Another epoch or seed gives another order and other shifts.
    let other_epoch = run(&ds, cfg, 4);
    assert_ne!(one[0].samples, other_epoch[0].samples);
    cfg.seed = 1;
    let other_seed = run(&ds, cfg, 3);
    assert_ne!(one[0].samples, other_seed[0].samples);
    // A sample's shift in an epoch does not depend on where it lands.
    let loader = Loader::new(&ds, &mut common::maps(), cfg).unwrap();
    for b in &other_seed {
        for (id, s) in b.samples.iter().zip(&b.shifts) {
            assert_eq!(loader.shift_of(3, *id), *s);
        }
    }
}

#[test]
fn validation_order_is_plain_and_drop_last_works() {
    let ds = four_logs("validation");
    let mut cfg = LoaderConfig::validation(32);
    cfg.drop_last = true;
    let b = run(&ds, cfg, 0);
    assert_eq!(b.len(), 3);
    let ids: Vec<SampleId> = b.iter().flat_map(|b| b.samples.clone()).collect();
    let want: Vec<SampleId> = (0..96).map(|i| ds.sample_id(i).unwrap()).collect();
    assert_eq!(ids, want);
    assert!(b.iter().all(|b| b.shifts.iter().all(|s| s.is_none())));
    assert_eq!(
        (b[0].channels, b[0].size, b[0].images.len()),
        (3, 224, 32 * 3 * 224 * 224)
    );
}

#[test]
fn split_keeps_each_route_on_one_side() {
    let ds = four_logs("split");
    let names = |d: &Dataset| -> Vec<String> { d.logs().iter().map(|l| l.route_name()).collect() };
    let (tr, va) = ds
        .split(&Split::Fraction {
            val_fraction: 0.25,
            seed: 5,
        })
        .unwrap();
    assert_eq!((tr.logs().len(), va.logs().len()), (3, 1));
    let (tr2, va2) = ds
        .split(&Split::Fraction {
            val_fraction: 0.25,
            seed: 5,
        })
        .unwrap();
    assert_eq!((names(&tr), names(&va)), (names(&tr2), names(&va2)));
    let mut all: Vec<String> = names(&tr).into_iter().chain(names(&va)).collect();
    all.sort();
    assert_eq!(all, ["0", "1", "2", "3"]);
    assert_eq!(tr.len() + va.len(), ds.len());
    // Every sample of a validation route stays out of training.
    let val_routes: BTreeSet<String> = names(&va).into_iter().collect();
    assert!(tr
        .logs()
        .iter()
        .all(|l| !val_routes.contains(&l.route_name())));

    // Explicit lists, by route id or file stem.
    let (tr, va) = ds
        .split(&Split::Routes {
            val: vec!["2".into(), "route_0".into()],
            train: None,
        })
        .unwrap();
    assert_eq!(names(&va), ["0", "2"]);
    assert_eq!(names(&tr), ["1", "3"]);
    let (tr, _) = ds
        .split(&Split::Routes {
            val: vec!["2".into()],
            train: Some(vec!["3".into()]),
        })
        .unwrap();
    assert_eq!(names(&tr), ["3"]);
    let e = ds
        .split(&Split::Routes {
            val: vec!["9".into()],
            train: None,
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains("\"9\""), "{e}");
    let e = ds
        .split(&Split::Routes {
            val: vec!["2".into()],
            train: Some(vec!["2".into()]),
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains("both"), "{e}");
}

#[test]
fn info_counts_routes_frames_and_commands() {
    let ds = four_logs("info");
    let s = ds.stats();
    assert_eq!((s.routes, s.frames, s.samples), (4, 50 + 60 + 70 + 80, 100));
    assert_eq!(s.commands.values().sum::<u64>(), s.frames);
    assert!(s.commands.len() == 2, "{:?}", s.commands);
    let km = s.frames as f64 - 4.0; // 8 m/s at 20 Hz = 0.4 m a frame, minus the first of each
    assert!(
        (s.driven_km - km * 0.4 / 1000.0).abs() < 1e-4,
        "{}",
        s.driven_km
    );
    assert_eq!(s.scenarios.get("ConstructionObstacle"), Some(&4));
    assert_eq!(s.events.get("collision"), Some(&4));
}
