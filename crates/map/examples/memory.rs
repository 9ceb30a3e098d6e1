//! Where a built map's memory goes: `cargo run --release -p priboot-map --example memory --
//! MAP.xodr`. Counts live heap bytes with a counting allocator around the build, prints the
//! peak during the build, the built structures by part ([`Map::heap_breakdown`]) and the
//! parsed model (measured as the bytes a clone of it allocates, i.e. without spare capacity).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

use priboot_map::Map;

struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts sizes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let n = LIVE.fetch_add(l.size(), Relaxed) + l.size();
        PEAK.fetch_max(n, Relaxed);
        System.alloc(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        LIVE.fetch_sub(l.size(), Relaxed);
        System.dealloc(p, l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        let n = LIVE.fetch_add(new, Relaxed) + new;
        PEAK.fetch_max(n, Relaxed);
        LIVE.fetch_sub(l.size(), Relaxed);
        System.realloc(p, l, new)
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn mb(n: usize) -> f64 {
    n as f64 / 1e6
}

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: memory MAP.xodr");
        std::process::exit(2);
    };
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
    };
    let base = LIVE.load(Relaxed);
    PEAK.store(base, Relaxed);
    let t = std::time::Instant::now();
    let map = match Map::from_xodr_str(&path, &text) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    println!(
        "{path}: {} lanes, {} index chords, built in {:.2?}; live heap {:.1} MB, peak during the build {:.1} MB (beside the {:.1} MB text)",
        map.lanes().len(),
        map.index_segments(),
        t.elapsed(),
        mb(LIVE.load(Relaxed) - base),
        mb(PEAK.load(Relaxed) - base),
        mb(text.len())
    );
    for (part, bytes) in map.heap_breakdown() {
        println!("  {part}: {:.1} MB", mb(bytes));
    }
    let before = LIVE.load(Relaxed);
    let model = map.opendrive().clone();
    println!(
        "  parsed model (clone): {:.1} MB",
        mb(LIVE.load(Relaxed) - before)
    );
    drop(model);
}
