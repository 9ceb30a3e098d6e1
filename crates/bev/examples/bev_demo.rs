//! Renders a synthetic scene before a junction of a map, for looking at:
//! `cargo run --release -p priboot-bev --example bev_demo -- MAP.xodr OUT_DIR [faithful|priboot] [NTH]`
//! writes full.png, resize256.png (our INTER_AREA), net_direct.png, net_resize.png and prints the direct-vs-resize error.

use priboot_bev::{area_resize, demo, BevConfig, BevRenderer, Preset, RgbImage, NET, RESIZED};
use priboot_map::Map;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let map = Map::from_file(&args[1]).expect("map");
    let out = std::path::PathBuf::from(&args[2]);
    std::fs::create_dir_all(&out).unwrap();
    let preset = args
        .get(3)
        .and_then(|p| Preset::parse(p))
        .unwrap_or(Preset::Faithful);
    let nth: usize = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(0);
    let ego = demo::junction_approaches(&map)[nth];
    let snap = demo::scene(&map, &ego, 30);
    let t = std::time::Instant::now();
    let mut bev = BevRenderer::new(&map, BevConfig::new(preset));
    println!(
        "static layers: {:?} in {:.2?}",
        bev.static_layers().counts(),
        t.elapsed()
    );
    let p = snap.ego.pose;
    println!(
        "ego at {:.2},{:.2},{:.2}",
        p.location.x, p.location.y, p.yaw_deg
    );
    let full = bev.render_rgb(&snap);
    full.save_png(&out.join("full.png")).unwrap();
    let direct = bev.render_network_rgb(&snap);
    direct.save_png(&out.join("net_direct.png")).unwrap();
    let small = area_resize(&full, RESIZED, RESIZED);
    small.save_png(&out.join("resize256.png")).unwrap();
    let mut crop = RgbImage::new(NET, NET);
    for y in 0..NET {
        for x in 0..NET {
            let px = small.pixel(y + 16, x + 16);
            crop.data[(y * NET + x) * 3..(y * NET + x) * 3 + 3].copy_from_slice(&px);
        }
    }
    crop.save_png(&out.join("net_resize.png")).unwrap();
    let mad: f64 = direct
        .data
        .iter()
        .zip(&crop.data)
        .map(|(a, b)| (*a as f64 - *b as f64).abs())
        .sum::<f64>()
        / direct.data.len() as f64;
    println!("direct vs resize (8-bit RGB of the 224 crop): mean abs diff {mad:.3}");
}
