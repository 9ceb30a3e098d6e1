//! The figures drawn from fixed values: written, of the stated size, the data where it
//! belongs, text in the title, legend and axis-label bands, and a clear error when the file
//! cannot be written. The PNGs stay in the test's temp dir (printed) for looking at.

use priboot_plot::{bar_chart, line_plot, BarChart, Curve, LinePlot, COLORS, HEIGHT, WIDTH};
use std::path::PathBuf;
use tiny_skia::Pixmap;

fn out_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("priboot-plot-figures");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn count(
    pm: &Pixmap,
    rgb: [u8; 3],
    rows: std::ops::Range<u32>,
    cols: std::ops::Range<u32>,
) -> usize {
    let mut n = 0;
    for y in rows {
        for x in cols.clone() {
            let p = pm.pixel(x, y).unwrap();
            if [p.red(), p.green(), p.blue()] == rgb {
                n += 1;
            }
        }
    }
    n
}

fn dark(pm: &Pixmap, rows: std::ops::Range<u32>, cols: std::ops::Range<u32>) -> usize {
    count(pm, [0, 0, 0], rows, cols)
}

#[test]
fn bar_chart_has_bars_in_proportion_and_its_labels() {
    let path = out_dir().join("bars.png");
    let cats = vec![
        "autopilot".to_string(),
        "expert".to_string(),
        "standstill".to_string(),
    ];
    let values = vec![vec![50.0, 25.0], vec![100.0, 80.0], vec![0.0, f64::NAN]];
    bar_chart(
        &BarChart {
            title: "DS and IRS per agent",
            y_label: "score (0-100)",
            y_max: 100.0,
            categories: &cats,
            series: &["DS", "IRS"],
            values: &values,
        },
        &path,
    )
    .unwrap();
    eprintln!("{}", path.display());
    let pm = Pixmap::load_png(&path).unwrap();
    assert_eq!((pm.width(), pm.height()), (WIDTH, HEIGHT));
    let (w, h) = (WIDTH, HEIGHT);
    // Bars: the tallest column of a colour in each third of the width (a group), below the
    // legend, is the bar's height; the DS bar of 100 is twice the one of 50, and so on.
    let third = |g: u32| (g * w / 3)..((g + 1) * w / 3);
    let height = |rgb: [u8; 3], g: u32| {
        third(g)
            .map(|x| count(&pm, rgb, 80..h, x..x + 1))
            .max()
            .unwrap_or(0) as f64
    };
    let (blue, orange) = (COLORS[0].1, COLORS[1].1);
    let ds50 = height(blue, 0);
    assert!(ds50 > 150.0, "{ds50}");
    assert!(
        (height(blue, 1) / ds50 - 2.0).abs() < 0.02,
        "{}",
        height(blue, 1)
    );
    assert!((height(orange, 1) / height(blue, 1) - 0.8).abs() < 0.02);
    assert!((height(orange, 0) / ds50 - 0.5).abs() < 0.02);
    // 0 is a one-pixel sliver, NaN no bar.
    assert!(height(blue, 2) <= 2.0 && height(orange, 2) == 0.0);
    assert!(count(&pm, blue, 0..100, 0..w) > 100, "legend swatch for DS");
    assert!(
        count(&pm, COLORS[1].1, 0..100, 0..w) > 100,
        "legend swatch for IRS"
    );
    // Text: the title, the y label (left band), the agent names (bottom band).
    assert!(dark(&pm, 0..45, 0..w) > 300, "title");
    assert!(dark(&pm, 100..h - 80, 0..30) > 200, "y label");
    assert!(dark(&pm, h - 60..h, 100..w) > 300, "agent names");
}

#[test]
fn line_plot_draws_curves_marker_and_returns_its_axis() {
    let path = out_dir().join("lines.png");
    let curves = vec![
        Curve {
            name: "train".into(),
            points: vec![(1.0, 0.9), (2.0, 0.5), (3.0, 0.4)],
        },
        Curve {
            name: "validation".into(),
            points: vec![(1.0, 1.0), (2.0, 0.6), (3.0, f64::NAN)],
        },
    ];
    let (lo, hi) = line_plot(
        &LinePlot {
            title: "Training loss per epoch",
            x_label: "epoch",
            y_label: "loss (L1)",
            curves: &curves,
            y_from_zero: true,
            integer_x: true,
            marker: Some(("best epoch (2)", 2.0)),
        },
        &path,
    )
    .unwrap();
    eprintln!("{}", path.display());
    assert_eq!((lo, hi), (0.0, 1.0));
    let pm = Pixmap::load_png(&path).unwrap();
    let (w, h) = (WIDTH, HEIGHT);
    // Three dots of 6×6 for train, two for validation (the NaN one skipped), plus their
    // legend dots; the lines are anti-aliased and not counted exactly.
    assert!(count(&pm, COLORS[0].1, 0..h, 0..w) >= 4 * 36);
    assert!(count(&pm, COLORS[1].1, 0..h, 0..w) >= 3 * 36);
    assert!(dark(&pm, 0..45, 0..w) > 300, "title");
    assert!(dark(&pm, h - 30..h, 0..w) > 50, "x label");
    assert!(dark(&pm, 100..h - 80, 0..30) > 100, "y label");

    // Without finite points: the empty axes, and (0, 0).
    let empty = vec![Curve {
        name: "none".into(),
        points: vec![(f64::NAN, 1.0)],
    }];
    let p = LinePlot {
        title: "empty",
        x_label: "x",
        y_label: "y",
        curves: &empty,
        y_from_zero: false,
        integer_x: false,
        marker: None,
    };
    assert_eq!(
        line_plot(&p, &out_dir().join("empty.png")).unwrap(),
        (0.0, 0.0)
    );
}

#[test]
fn an_unwritable_path_is_an_error_naming_it() {
    let path = out_dir().join("no such dir").join("bars.png");
    let err = bar_chart(
        &BarChart {
            title: "t",
            y_label: "y",
            y_max: 100.0,
            categories: &[],
            series: &[],
            values: &[],
        },
        &path,
    )
    .unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("no such dir/bars.png") && msg.contains("writing"),
        "{msg}"
    );
    assert_eq!(err.path, path);
    assert!(!path.exists());
}
