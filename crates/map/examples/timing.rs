//! Rough timings of build and queries, best of 7 (use `--release`).
use std::time::{Duration, Instant};

fn best<T>(n: usize, mut f: impl FnMut() -> T) -> (Duration, T) {
    let mut b = Duration::MAX;
    let mut out = None;
    for _ in 0..n {
        let t = Instant::now();
        let r = f();
        b = b.min(t.elapsed());
        out = Some(r);
    }
    (b, out.unwrap())
}

fn main() {
    let path = std::env::args().nth(1).expect("map file");
    let text = std::fs::read_to_string(&path).unwrap();
    let (tx, _) = best(7, || {
        roxmltree::Document::parse(&text)
            .unwrap()
            .root()
            .children()
            .count()
    });
    let (tb, map) = best(7, || priboot_map::Map::from_xodr_str("m", &text).unwrap());
    println!(
        "xml only {tx:?}; build {tb:?} ({} lanes, {} chords)",
        map.lanes().len(),
        map.index_segments()
    );
    let (tg, w) = best(7, || map.generate_waypoints(2.0));
    println!("generate_waypoints(2) {tg:?} ({})", w.len());
}
