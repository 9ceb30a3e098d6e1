//! `cargo bench -p priboot-bev`: one core, release. Town10HD before a junction, 100 actors,
//! a 150-point route, a red light; the ego moves along its lane over 50 frames.
//!
//! Compares side by side:
//! - full 1000x800 RGB, all layers (ours: vector statics + scanline fill into layer bits);
//! - the same polygons filled with tiny-skia (painter's order, no anti-aliasing);
//! - the network input drawn directly at 224x224 with area coverage;
//! - the straightforward network input: full RGB, INTER_AREA resize to 256, crop, normalise.

use std::hint::black_box;
use std::time::Instant;

use priboot_bev::{demo, BevConfig, BevRenderer, Preset, RgbImage, FULL_COLS, FULL_ROWS, NET};
use priboot_map::Map;
use priboot_snapshot::WorldSnapshot;

const MAP: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/maps/Town10HD.xodr"
);

/// Nanoseconds this thread has run on a CPU (`/proc/thread-self/schedstat`, field 1): the
/// VM's 2 cores are shared, so wall time includes other processes' slices; this does not.
fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(0)
}

/// Per-frame times in ms over `reps` passes of all frames: (median wall of single frames,
/// median over passes of CPU time per frame, least CPU time per frame of any pass). Under
/// load (8 people share the 2 cores) the least pass is the steadiest number: other
/// processes' cache pollution only ever adds to it.
fn time(
    frames: &[WorldSnapshot],
    reps: usize,
    mut f: impl FnMut(&WorldSnapshot),
) -> (f64, f64, f64) {
    for s in frames.iter().take(5) {
        f(s); // warm-up
    }
    let mut wall = Vec::new();
    let mut cpu = Vec::new();
    for _ in 0..reps {
        let c0 = thread_cpu_ns();
        for s in frames {
            let t0 = Instant::now();
            f(s);
            wall.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        cpu.push((thread_cpu_ns() - c0) as f64 / 1e6 / frames.len() as f64);
    }
    wall.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    (wall[wall.len() / 2], cpu[cpu.len() / 2], cpu[0])
}

fn tiny_skia_frame(
    polys: &[(priboot_bev::Layer, bool, Vec<[f32; 2]>)],
    pixmap: &mut tiny_skia::Pixmap,
    palette: &priboot_bev::Palette,
) {
    pixmap.fill(tiny_skia::Color::BLACK);
    let mut paint = tiny_skia::Paint {
        anti_alias: false,
        ..Default::default()
    };
    for (layer, erase, pts) in polys {
        if *erase {
            continue;
        }
        let c = palette.color(*layer);
        paint.set_color_rgba8(c[0], c[1], c[2], 255);
        let mut pb = tiny_skia::PathBuilder::new();
        pb.move_to(pts[0][0], pts[0][1]);
        for p in &pts[1..] {
            pb.line_to(p[0], p[1]);
        }
        pb.close();
        if let Some(path) = pb.finish() {
            pixmap.fill_path(
                &path,
                &paint,
                tiny_skia::FillRule::Winding,
                tiny_skia::Transform::identity(),
                None,
            );
        }
    }
}

fn main() {
    if std::env::args().any(|a| a == "--test") {
        return; // `cargo test --benches` smoke mode
    }
    let map = Map::from_file(MAP).expect("Town10HD");
    let ego = demo::junction_approaches(&map)[3];
    let base = demo::scene(&map, &ego, 100);
    let mut frames = Vec::new();
    let route: Vec<_> = demo::follow_lane(&map, &ego, 60);
    for k in 0..50.min(route.len() - 1) {
        let mut s = base.clone();
        let (a, b) = (route[k], route[k + 1]);
        s.ego.pose.location = a;
        s.ego.pose.yaw_deg = (b.y - a.y).atan2(b.x - a.x).to_degrees();
        s.route = route[k..].to_vec();
        frames.push(s);
    }
    let mut bev = BevRenderer::new(&map, BevConfig::new(Preset::Faithful));
    let (road, marks, verts) = bev.static_layers().counts();
    println!(
        "Town10HD: {} frames, {} actors, route {} pts; static layers {road} road + {marks} marking polygons, {verts} vertices",
        frames.len(),
        base.actors.len(),
        base.route.len()
    );
    let mut img = RgbImage::new(FULL_COLS, FULL_ROWS);
    let mut x = vec![0f32; 3 * NET * NET];
    let reps = 10;
    // `cargo bench -p priboot-bev -- direct`: the direct network input (200 passes, for the
    // bar and for profiling) beside the straightforward path, with their difference.
    if std::env::args().any(|a| a == "direct") {
        let t = time(&frames, 200, |s| {
            bev.render_network_input_into(s, &mut x);
            black_box(&x);
        });
        let resize = time(&frames, 3, |s| {
            black_box(bev.render_network_input_via_resize(s));
        });
        // As the dataset loader writes them: each frame into the next of 64 slots of a
        // 38.5 MB batch, which is not in cache; the streamed path (the loader's) and
        // compositing in place (the path above) alternate pass by pass.
        let (streamed, in_place) = batch_slots(&mut bev, &frames, 40);
        // FNV-1a over the bits of every frame's input: the same value from two versions
        // means they draw identical inputs.
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        for s in &frames {
            bev.render_network_input_into(s, &mut x);
            for v in &x {
                for byte in v.to_bits().to_le_bytes() {
                    h = (h ^ byte as u64).wrapping_mul(0x100_0000_01b3);
                }
            }
        }
        let polys = bev.frame_polygons(&frames[0], priboot_bev::Grid::network());
        let mut per = std::collections::BTreeMap::new();
        for (l, _, p) in &polys {
            let e = per.entry(*l).or_insert((0usize, 0usize));
            e.0 += 1;
            e.1 += p.len();
        }
        println!("first frame, (polygons, vertices) per layer: {per:?}");
        println!(
            "{:<58} {:>10} {:>10} {:>10}",
            "per frame (ms)", "wall med", "CPU med", "CPU min"
        );
        row(
            "network input 3x224x224, direct (ours)        [<= 0.3 ms]",
            t,
        );
        row("network input via full RGB + area resize + crop", resize);
        row(
            "direct into a 64-sample batch, streamed (loader's)",
            streamed,
        );
        row("direct into a 64-sample batch, in place", in_place);
        report_difference(&mut bev, &frames);
        println!("checksum of the 50 direct inputs: {h:016x}");
        // BEV_REFERENCE=FILE: writes the 50 inputs there if FILE does not exist, else
        // compares them with it (another version's inputs).
        if let Some(path) = std::env::var_os("BEV_REFERENCE") {
            let mut all = Vec::with_capacity(frames.len() * x.len());
            for s in &frames {
                bev.render_network_input_into(s, &mut x);
                all.extend_from_slice(&x);
            }
            match std::fs::read(&path) {
                Ok(bytes) if bytes.len() == all.len() * 4 => {
                    let (mut max, mut n) = (0f32, 0usize);
                    for (v, b) in all.iter().zip(bytes.chunks_exact(4)) {
                        let r = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
                        max = max.max((v - r).abs());
                        n += (v.to_bits() != r.to_bits()) as usize;
                    }
                    println!(
                        "vs reference inputs: {n} of {} values differ, by at most {max:e}",
                        all.len()
                    );
                }
                Ok(_) => println!("reference file has another size"),
                Err(_) => {
                    let bytes: Vec<u8> = all.iter().flat_map(|v| v.to_le_bytes()).collect();
                    std::fs::write(&path, bytes).expect("write reference");
                    println!("wrote reference inputs");
                }
            }
        }
        return;
    }
    let full = time(&frames, reps, |s| {
        bev.render_rgb_into(s, &mut img);
        black_box(&img);
    });
    let masks = time(&frames, reps, |s| {
        black_box(bev.render_masks(s));
    });
    let palette = bev.config().rules.palette;
    let mut pixmap = tiny_skia::Pixmap::new(FULL_COLS as u32, FULL_ROWS as u32).unwrap();
    let skia = time(&frames, reps, |s| {
        let polys = bev.full_frame_polygons(s);
        tiny_skia_frame(&polys, &mut pixmap, &palette);
        black_box(&pixmap);
    });
    let direct = time(&frames, reps * 4, |s| {
        bev.render_network_input_into(s, &mut x);
        black_box(&x);
    });
    let resize = time(&frames, reps, |s| {
        black_box(bev.render_network_input_via_resize(s));
    });
    let masks_net = time(&frames, reps, |s| {
        black_box(bev.render_mask_tensor(s));
    });
    println!(
        "{:<58} {:>10} {:>10} {:>10}",
        "per frame (ms)", "wall med", "CPU med", "CPU min"
    );
    row(
        "full 1000x800 RGB, all layers (ours)            [<= 2 ms]",
        full,
    );
    row("full 1000x800 14 masks (ours)", masks);
    row("full 1000x800 RGB, same polygons with tiny-skia", skia);
    row(
        "network input 3x224x224, direct (ours)        [<= 0.3 ms]",
        direct,
    );
    row("network input via full RGB + area resize + crop", resize);
    row("mask tensor 14x224x224, direct (ours)", masks_net);
    report_difference(&mut bev, &frames);
}

/// (streamed, in place) times per frame over `reps` alternating passes of 64 frames, each
/// into its own slot of a 64-sample batch: (median wall of single frames, median CPU per
/// frame of the passes, least pass).
fn batch_slots(
    bev: &mut BevRenderer,
    frames: &[WorldSnapshot],
    reps: usize,
) -> ((f64, f64, f64), (f64, f64, f64)) {
    const SLOTS: usize = 64;
    let n = 3 * NET * NET;
    let mut batch = vec![0f32; SLOTS * n];
    let mut wall = [Vec::new(), Vec::new()];
    let mut cpu = [Vec::new(), Vec::new()];
    for _ in 0..reps {
        for (v, (wall, cpu)) in wall.iter_mut().zip(&mut cpu).enumerate() {
            let c0 = thread_cpu_ns();
            for (slot, s) in batch.chunks_exact_mut(n).zip(frames.iter().cycle()) {
                let t0 = Instant::now();
                if v == 0 {
                    bev.render_network_input_streamed_into(s, slot);
                } else {
                    bev.render_network_input_into(s, slot);
                }
                wall.push(t0.elapsed().as_secs_f64() * 1e3);
            }
            black_box(&batch);
            cpu.push((thread_cpu_ns() - c0) as f64 / 1e6 / SLOTS as f64);
        }
    }
    let mut stats = [(0.0, 0.0, 0.0); 2];
    for ((wall, cpu), out) in wall.iter_mut().zip(&mut cpu).zip(&mut stats) {
        wall.sort_by(f64::total_cmp);
        cpu.sort_by(f64::total_cmp);
        *out = (wall[wall.len() / 2], cpu[cpu.len() / 2], cpu[0]);
    }
    (stats[0], stats[1])
}

fn row(name: &str, (m, a, l): (f64, f64, f64)) {
    println!("{name:<58} {m:>10.3} {a:>10.3} {l:>10.3}")
}

/// Prints the mean absolute difference between the direct and the resize-path network input.
fn report_difference(bev: &mut BevRenderer, frames: &[WorldSnapshot]) {
    let mut mad = 0.0;
    for s in frames {
        let a = bev.render_network_input(s);
        let b = bev.render_network_input_via_resize(s);
        mad += a
            .iter()
            .zip(&b)
            .map(|(p, q)| (p - q).abs() as f64)
            .sum::<f64>()
            / a.len() as f64;
    }
    mad /= frames.len() as f64;
    // ImageNet std ~0.226: x255x0.226 converts back to 8-bit RGB levels.
    println!(
        "direct vs resize network input: mean abs diff {mad:.4} normalised (~{:.2} of 255)",
        mad * 255.0 * 0.226
    );
}
