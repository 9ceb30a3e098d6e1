//! `priboot map render` on Town01: the map keeps its size and gets a legend band below it,
//! whose scale bar is as many pixels as its metres at the map's pixels per metre, with keys
//! in the colours the map is drawn in.

use std::process::Command;
use tiny_skia::Pixmap;

const TOWN01: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/maps/Town01.xodr"
);

/// The number after `key` in `s` (up to the next character that cannot be in a number).
fn number_after(s: &str, key: &str) -> f64 {
    let rest = &s[s.find(key).unwrap_or_else(|| panic!("{key:?} in {s}")) + key.len()..];
    let n: String = rest
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    n.parse()
        .unwrap_or_else(|_| panic!("number after {key:?} in {s}"))
}

fn rgb(pm: &Pixmap, x: u32, y: u32) -> [u8; 3] {
    let p = pm.pixel(x, y).unwrap();
    [p.red(), p.green(), p.blue()]
}

#[test]
fn the_town_map_has_a_legend_and_a_true_scale_bar() {
    let out = std::env::temp_dir().join(format!("priboot-map-render-{}.png", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_priboot"))
        .args(["map", "render", TOWN01, "--size", "1200", "-o"])
        .arg(&out)
        .output()
        .expect("run priboot map render");
    let stderr = String::from_utf8_lossy(&run.stderr).to_string();
    assert!(run.status.success(), "{stderr}");
    // "wrote F (WxH px: map WxH + legend, S px/m, N lanes, scale bar L m = P px)"
    let map_w = number_after(&stderr, "map ") as u32;
    let map_h = number_after(&stderr, &format!("map {map_w}x")) as u32;
    let px_per_m = number_after(&stderr, "legend, ");
    let metres = number_after(&stderr, "scale bar ");
    let bar_px = number_after(&stderr, " m = ");
    assert_eq!(map_w, 1200, "{stderr}");
    assert!(
        (bar_px - metres * px_per_m).abs() <= 1.0,
        "{metres} m at {px_per_m} px/m is not {bar_px} px"
    );
    assert!([50.0, 100.0, 200.0, 500.0].contains(&metres), "{metres} m");

    let pm = Pixmap::load_png(&out).unwrap();
    std::fs::remove_file(&out).ok();
    assert_eq!(pm.width(), map_w);
    assert!(pm.height() > map_h + 50, "no band: {}", pm.height());
    let band = map_h..pm.height();
    // The bar in the band: a row with a run of exactly `bar_px` ink pixels.
    const INK: [u8; 3] = [230, 230, 230];
    let longest_run = |y: u32| {
        let (mut best, mut run) = (0, 0);
        for x in 0..pm.width() {
            run = if rgb(&pm, x, y) == INK { run + 1 } else { 0 };
            best = best.max(run);
        }
        best
    };
    assert!(
        band.clone().any(|y| longest_run(y) == bar_px as u32),
        "no {bar_px}-px scale bar below the map"
    );
    // Keys in the map's own colours: driving lane, sidewalk, traffic light, yellow marking (Town01 has no white ones).
    for (what, want) in [
        ("driving", [70, 70, 70]),
        ("sidewalk", [150, 150, 140]),
        ("traffic light", [40, 220, 60]),
        ("yellow marking", [230, 190, 40]),
    ] {
        let n = band
            .clone()
            .flat_map(|y| (0..pm.width()).map(move |x| (x, y)))
            .filter(|&(x, y)| rgb(&pm, x, y) == want)
            .count();
        assert!(n > 20, "no {what} key in the legend ({n} px)");
    }
    // Ink (text) in the band, none of it over the map.
    let ink = band
        .flat_map(|y| (0..pm.width()).map(move |x| (x, y)))
        .filter(|&(x, y)| rgb(&pm, x, y) == INK)
        .count();
    assert!(ink > 2000, "little text in the band: {ink} px");
}
