//! Plots where users look (issue 28): `vbs simulate --plot`, `vbs sweep --plot` for a grid
//! (lines, a heat map; failed cases shown as such), each file opened and its panels, axes and
//! legends checked as the figure tests do; and `vbs figures` going on past a figure that
//! fails (issue 20 item 4).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn vbs(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vbs"))
        .args(args)
        .output()
        .expect("vbs runs")
}

fn ok(args: &[&str]) -> Output {
    let o = vbs(args);
    assert!(
        o.status.success(),
        "vbs {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn repo(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vbs-plots-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The contents of the SVG's `<text>` elements, unescaped.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(
                body[..body.find("</text>")?]
                    .trim()
                    .replace("&quot;", "\"")
                    .replace("&lt;", "<")
                    .replace("&gt;", ">")
                    .replace("&amp;", "&"),
            )
        })
        .collect()
}

fn has_texts(svg: &str, wanted: &[&str]) {
    let texts = svg_texts(svg);
    for w in wanted {
        assert!(texts.iter().any(|t| t == w), "no text {w:?} in {texts:?}");
    }
}

/// The RGB pixels of a PNG: width, height, rows of `3 * width` bytes.
fn decode(path: &Path) -> (usize, usize, Vec<u8>) {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut reader = png::Decoder::new(file).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width as usize, info.height as usize, buf)
}

/// How many pixels of colour `c` lie in the rectangle `[x0, x1) × [y0, y1)`.
fn count(
    img: &(usize, usize, Vec<u8>),
    c: (u8, u8, u8),
    (x0, y0, x1, y1): (usize, usize, usize, usize),
) -> usize {
    let (w, _, rgb) = img;
    (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| 3 * (y * w + x)))
        .filter(|&k| (rgb[k], rgb[k + 1], rgb[k + 2]) == c)
        .count()
}

const BLUE: (u8, u8, u8) = (0, 114, 178);

#[test]
fn simulate_plots_depth_pitch_fills_and_current_with_the_surface_and_events() {
    let dir = tmpdir("simulate");
    let svg = dir.join("pitch.svg");
    let png = dir.join("pitch.png");
    for p in [&svg, &png] {
        ok(&[
            "simulate",
            "--scenario",
            "pitch",
            "--plot",
            p.to_str().unwrap(),
            "--quiet",
        ]);
    }
    let text = std::fs::read_to_string(&svg).unwrap();
    has_texts(
        &text,
        &[
            "Simulated run: scenario pitch",
            "(a) Depth",
            "(b) Pitch",
            "(c) Tank fills",
            "(d) Pump current",
            "Time t [s]",
            "Depth Z [m]",
            "Pitch θ [deg]",
            "Fill fraction [1]",
            "Current [A]",
            // The legends: the surface, the curves, each event kind as it happened.
            "free surface",
            "depth",
            "fore",
            "aft",
            "fore tank",
            "aft tank",
            "empty (aft)",
            "stall (fore)",
            "events",
        ],
    );
    // One clipped group of curves per panel.
    assert_eq!(text.matches("<clipPath").count(), 4);
    // The depth axis runs down from the surface: 0 is labelled above 5 (SVG y grows down).
    let y_of = |label: &str| {
        text.lines()
            .filter(|l| {
                l.contains("text-anchor=\"end\"") && l.ends_with(&format!(">{label}</text>"))
            })
            .map(|l| {
                let y = l.split("y=\"").nth(1).unwrap();
                y[..y.find('"').unwrap()].parse::<f64>().unwrap()
            })
            .next()
            .unwrap_or_else(|| panic!("no tick label {label}"))
    };
    assert!(y_of("0") < y_of("5"), "depth grows downwards");
    let img = decode(&png);
    assert_eq!((img.0, img.1), (1800, 1300));
    // The depth curve is drawn in the first panel (blue), and in the second the pitch.
    assert!(count(&img, BLUE, (100, 60, 880, 620)) > 500);
    assert!(count(&img, BLUE, (1000, 60, 1780, 620)) > 500);
    // A bad name is refused before the run.
    let o = vbs(&[
        "simulate",
        "--scenario",
        "pitch",
        "--plot",
        dir.join("x.jpg").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains(".jpg"));
    assert!(o.stdout.is_empty());
}

/// Fill-limit over two keys, one value of which fails (a negative motor resistance).
const GRID: &str = r#"
run = "analyze:fill-limit"
[grid]
"actuator.motor_resistance" = [-1.0, 5.0, 10.0, 13.8, 20.0]
"actuator.nominal_voltage" = [12.0, 18.0, 24.0]
"#;

#[test]
fn a_grid_sweep_plots_lines_or_a_heat_map_with_its_failed_cases_shown_failed() {
    let dir = tmpdir("grid");
    let spec = dir.join("grid.toml");
    std::fs::write(&spec, GRID).unwrap();
    let rows = dir.join("rows.csv");
    let sweep = |plot: &Path, extra: &[&str]| {
        let mut args = vec![
            "sweep",
            spec.to_str().unwrap(),
            "--out",
            rows.to_str().unwrap(),
            "--quiet",
            "--plot",
            plot.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        ok(&args)
    };
    // Lines: the output against the key with more values, one line per value of the other.
    let lines = dir.join("lines.svg");
    sweep(
        &lines,
        &["--plot-output", "fill_fraction_limit,stall_pressure_pa"],
    );
    let text = std::fs::read_to_string(&lines).unwrap();
    has_texts(
        &text,
        &[
            "Sweep grid.toml: 15 cases (3 failed)",
            "fill_fraction_limit against actuator.motor_resistance",
            "stall_pressure_pa against actuator.motor_resistance",
            "actuator.motor_resistance",
            "fill_fraction_limit",
            "actuator.nominal_voltage = 12.0",
            "actuator.nominal_voltage = 24.0",
            "actuator.nominal_voltage = 12.0: failed",
        ],
    );
    assert_eq!(text.matches("<clipPath").count(), 2, "one panel per output");
    // Heat map: both keys as axes, the colour bar labelled with the output, the failed cells
    // hatched with their own legend entry.
    let heat = dir.join("heat.svg");
    sweep(&heat, &["--plot-as", "heatmap"]);
    let text = std::fs::read_to_string(&heat).unwrap();
    has_texts(
        &text,
        &[
            "fill_fraction_limit over actuator.motor_resistance and actuator.nominal_voltage",
            "actuator.motor_resistance",
            "actuator.nominal_voltage",
            "fill_fraction_limit",
            "failed case",
        ],
    );
    // 12 cells in colour (not grey: a failure is no value), 3 hatched (grey, crossed).
    let cells = text
        .lines()
        .filter(|l| l.starts_with("<rect") && !l.contains("#E0E0E0") && !l.contains("#FFFFFF"))
        .filter(|l| !l.contains("fill=\"none\""))
        .count();
    assert!(cells >= 12, "{cells} coloured rects");
    let hatched = text
        .lines()
        .filter(|l| l.contains("fill=\"#E0E0E0\""))
        .count();
    assert_eq!(hatched, 3 + 1, "three failed cells and the legend's swatch");
    let png = dir.join("heat.png");
    sweep(&png, &["--plot-as", "heatmap"]);
    let img = decode(&png);
    assert_eq!((img.0, img.1), (900, 650));
    assert!(
        count(&img, (0xE0, 0xE0, 0xE0), (100, 80, 790, 580)) > 1000,
        "the failed cells are drawn"
    );
    // What a plot cannot draw is refused before any case runs, naming why.
    let (csv, refused) = (dir.join("x.csv"), dir.join("x.png"));
    for (extra, needle) in [
        (vec!["--plot-output", "nope"], "fill_fraction_limit"),
        (vec!["--plot-as", "heatmap", "--shard", "1/2"], "--shard"),
    ] {
        let mut args = vec![
            "sweep",
            spec.to_str().unwrap(),
            "--out",
            csv.to_str().unwrap(),
            "--plot",
            refused.to_str().unwrap(),
        ];
        args.extend(extra);
        let o = vbs(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(needle),
            "{args:?}"
        );
        assert!(!refused.exists());
    }
}

/// A figure that fails is said and the others are still written, then exit 1 (it stopped at
/// the first before). A motor of 6.9 Ω makes Fig. 7's efficiency study fail (the integrator's
/// step size falls below its minimum).
#[test]
fn figures_go_on_past_a_figure_that_fails_then_exit_1() {
    let dir = tmpdir("figures");
    let o = vbs(&[
        "figures",
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "actuator.motor_resistance=6.9",
        "--only",
        "5,7,8,11",
        "--quiet",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("1 of 4 figures failed (Fig. 7)"), "{err}");
    for stem in [
        "fig05_venting",
        "fig08_energy_per_cycle",
        "fig11_tank_sizing",
    ] {
        for ext in ["png", "svg", "csv"] {
            assert!(dir.join(format!("{stem}.{ext}")).is_file(), "{stem}.{ext}");
        }
    }
    assert!(!dir.join("fig07_average_efficiency.png").exists());
    // A figure these parameters cannot make, asked for, is the input's fault (exit 2); the
    // others are written all the same.
    let o = vbs(&[
        "figures",
        "--out",
        dir.to_str().unwrap(),
        "--params",
        &repo("data/demo_platform.toml"),
        "--only",
        "14,18",
        "--quiet",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("Fig. 14"), "{err}");
    assert!(dir.join("fig18_pool_maneuvers.png").is_file());
}
