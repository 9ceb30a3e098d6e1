//! The overlay helpers on a blank pixmap: the scale bar is as long as its metres at the given
//! pixels per metre, legend keys and labels land where the layout says and wrap at the width
//! given, nothing is drawn outside the bounds returned, and `extend` places the figure.

use priboot_plot::overlay::{
    axes_hint, extend, legend, legend_layout, nice_length, scale_bar, Key, LegendEntry, Style,
};
use tiny_skia::{Color, Pixmap};

fn blank(w: u32, h: u32) -> Pixmap {
    let mut pm = Pixmap::new(w, h).unwrap();
    pm.fill(Color::WHITE);
    pm
}

fn rgb(pm: &Pixmap, x: u32, y: u32) -> [u8; 3] {
    let p = pm.pixel(x, y).unwrap();
    [p.red(), p.green(), p.blue()]
}

/// Pixels that are not white, as (x, y).
fn inked(pm: &Pixmap) -> Vec<(u32, u32)> {
    let mut v = Vec::new();
    for y in 0..pm.height() {
        for x in 0..pm.width() {
            if rgb(pm, x, y) != [255, 255, 255] {
                v.push((x, y));
            }
        }
    }
    v
}

#[test]
fn nice_lengths_are_1_2_5_and_not_over_the_room() {
    assert_eq!(nice_length(0.6), None);
    assert_eq!(nice_length(f64::NAN), None);
    assert_eq!(nice_length(1.0), Some(1.0));
    assert_eq!(nice_length(7.3), Some(5.0));
    assert_eq!(nice_length(19.9), Some(10.0));
    assert_eq!(nice_length(20.0), Some(20.0));
    assert_eq!(nice_length(140.0), Some(100.0));
    assert_eq!(nice_length(260.0), Some(200.0));
    assert_eq!(nice_length(999.0), Some(500.0));
}

#[test]
fn the_scale_bar_is_its_metres_times_the_pixels_per_metre() {
    for (px_per_m, max_px, metres, scale) in [
        (3.7, 400.0, 100.0, 2.0),
        (4.0, 300.0, 50.0, 2.0),
        (0.83, 900.0, 1000.0, 6.0),
    ] {
        let mut pm = blank(1400, 200);
        let style = Style::light(scale);
        let sb = scale_bar(&mut pm, 20.3, 40.0, px_per_m, max_px, &style).unwrap();
        assert_eq!(sb.metres, metres);
        let want = (metres * px_per_m).round() as u32;
        assert_eq!(sb.bar.width() as u32, want);
        // The bar's middle row: ink from its left end, `want` pixels, then paper.
        let y = (sb.bar.top() + sb.bar.height() / 2.0) as u32;
        let x0 = sb.bar.left() as u32;
        assert_eq!(x0, 20);
        let run = (x0..1400)
            .take_while(|&x| rgb(&pm, x, y) == [0, 0, 0])
            .count();
        assert_eq!(run as u32, want, "bar at {px_per_m} px/m");
        assert_eq!(rgb(&pm, x0 - 1, y), [255, 255, 255]);
        // The label is drawn to the right of the bar, and nothing outside the bounds.
        let b = sb.bounds;
        let label = inked(&pm)
            .into_iter()
            .filter(|&(x, _)| x as f32 > sb.bar.right() + 1.0)
            .count();
        assert!(label > 20, "no label after the bar");
        for (x, y) in inked(&pm) {
            assert!(
                (x as f32) >= b.left()
                    && (x as f32) < b.right()
                    && (y as f32) >= b.top()
                    && (y as f32) < b.bottom(),
                "({x}, {y}) outside {b:?}"
            );
        }
    }
    let mut pm = blank(100, 100);
    assert!(scale_bar(&mut pm, 0.0, 0.0, 4.0, 3.0, &Style::light(2.0)).is_none());
    assert!(scale_bar(&mut pm, 0.0, 0.0, 0.0, 300.0, &Style::light(2.0)).is_none());
}

#[test]
fn legend_keys_and_labels_land_where_the_layout_says_and_wrap() {
    let entries = vec![
        LegendEntry::new("route", [40, 90, 230], Key::Line(4.0)),
        LegendEntry::new("driven path", [20, 160, 60], Key::Dashed(4.0)),
        LegendEntry::new("lanes", [150, 150, 140], Key::Box),
        LegendEntry::new("collision", [220, 20, 20], Key::Dot(6.0)),
    ];
    let style = Style::light(2.0);
    let wide = legend_layout(&entries, &style, 2000.0);
    let narrow = legend_layout(&entries, &style, 260.0);
    // One row when it fits, more rows (each under the width) when it does not.
    assert!(wide.keys.iter().all(|k| k.1 == wide.keys[0].1));
    assert!(narrow.keys.iter().any(|k| k.1 > narrow.keys[0].1));
    assert!(narrow.width <= 260.0 && narrow.height > wide.height);

    let mut pm = blank(400, 300);
    // A grey paper shows where the legend's box is.
    let style = Style {
        paper: [250, 250, 200],
        ..style
    };
    let l = legend(&mut pm, &entries, 10.0, 20.0, 260.0, &style);
    assert_eq!(l, narrow);
    for (e, &(kx, ky)) in entries.iter().zip(&l.keys) {
        let (kw, kh) = l.key_size;
        let (cx, cy) = ((10.0 + kx + kw / 2.0) as u32, (20.0 + ky + kh / 2.0) as u32);
        assert_eq!(rgb(&pm, cx, cy), e.rgb, "{} key", e.label);
        // Its label: ink right of the key, on the key's row.
        let ink = (0..l.key_size.1 as u32 + 10)
            .flat_map(|dy| {
                let y = (20.0 + ky) as u32 + dy;
                ((10.0 + kx + kw) as u32..(10.0 + kx + kw + 40.0) as u32).map(move |x| (x, y))
            })
            .filter(|&(x, y)| rgb(&pm, x, y) == [0, 0, 0])
            .count();
        assert!(ink > 10, "{} label", e.label);
    }
    // Nothing outside the box; the box is paper where nothing else is.
    for (x, y) in inked(&pm) {
        assert!(
            x >= 10 && (x as f32) < 10.0 + l.width && y >= 20 && (y as f32) < 20.0 + l.height,
            "({x}, {y}) outside the legend"
        );
    }
    assert_eq!(rgb(&pm, 11, 21), [250, 250, 200]);
    // For looking at.
    scale_bar(&mut pm, 10.0, 200.0, 3.7, 300.0, &Style::light(2.0)).unwrap();
    axes_hint(&mut pm, 300.0, 200.0, &Style::light(2.0)).unwrap();
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    pm.save_png(dir.join("priboot-plot-overlay.png")).unwrap();
    println!("{}", dir.join("priboot-plot-overlay.png").display());
}

#[test]
fn axes_hint_stays_in_its_box_and_extend_places_the_figure() {
    let mut pm = blank(200, 200);
    let r = axes_hint(&mut pm, 30.0, 40.0, &Style::light(3.0)).unwrap();
    let ink = inked(&pm);
    assert!(ink.len() > 100);
    for (x, y) in ink {
        assert!(
            (x as f32) >= r.left() - 2.0
                && (x as f32) < r.right() + 2.0
                && (y as f32) >= r.top() - 2.0
                && (y as f32) < r.bottom() + 2.0,
            "({x}, {y}) outside {r:?}"
        );
    }

    let mut fig = blank(10, 6);
    fig.fill(Color::from_rgba8(1, 2, 3, 255));
    let big = extend(&fig, 4, 5, 6, 7, [9, 9, 9]).unwrap();
    assert_eq!((big.width(), big.height()), (20, 18));
    assert_eq!(rgb(&big, 4, 5), [1, 2, 3]);
    assert_eq!(rgb(&big, 13, 10), [1, 2, 3]);
    assert_eq!(rgb(&big, 3, 5), [9, 9, 9]);
    assert_eq!(rgb(&big, 14, 11), [9, 9, 9]);
}
