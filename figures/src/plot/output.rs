//! Output: the files a figure is written to (PNG, SVG, CSV), the CSV text, the extension check.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::clip::PixelRect;
use super::error::PlotError;
use super::model::Figure;
use super::prepare::{PreparedPanel, prepare};
use super::{png, svg};

/// Write `DIR/NAME.png`, `DIR/NAME.svg` and `DIR/NAME.csv` (creating `dir`
/// if needed); return the three paths in that order.
pub fn render(fig: &Figure, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let panels = prepare(fig)?;
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let png = dir.join(format!("{}.png", fig.name));
    let svg = dir.join(format!("{}.svg", fig.name));
    let csv_path = dir.join(format!("{}.csv", fig.name));
    write_png(fig, &panels, &png)?;
    write_svg(fig, &panels, &svg)?;
    write_file(&csv_path, csv(fig).as_bytes())?;
    Ok(vec![png, svg, csv_path])
}

/// The file formats [`render_to`] writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.png`
    Png,
    /// `.svg`
    Svg,
}

/// The format a plot file's extension asks for (`.png` or `.svg`, case-insensitive); any
/// other extension, or none, is [`PlotError::Extension`]. Commands call this on `--plot`
/// before any work, so a bad name is refused at once, not after a long computation.
pub fn check_extension(path: &Path) -> Result<Format, PlotError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("png") => Ok(Format::Png),
        Some("svg") => Ok(Format::Svg),
        _ => Err(PlotError::Extension {
            path: path.to_path_buf(),
            extension: path
                .extension()
                .map(|e| format!(".{}", e.to_string_lossy()))
                .unwrap_or_default(),
        }),
    }
}

/// Write only the PNG or the SVG, chosen by the extension of `path`
/// (`.png` or `.svg`, case-insensitive); any other extension is refused.
pub fn render_to(fig: &Figure, path: &Path) -> Result<(), PlotError> {
    let format = check_extension(path)?;
    let panels = prepare(fig)?;
    match format {
        Format::Png => write_png(fig, &panels, path).map(|_| ()),
        Format::Svg => write_svg(fig, &panels, path).map(|_| ()),
    }
}

/// The axes a panel is drawn with, automatic ranges resolved: each `(start, end)` in data
/// units (a flipped axis has `start > end`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PanelAxes {
    /// The x axis, left to right.
    pub x: (f64, f64),
    /// The y axis, bottom to top.
    pub y: (f64, f64),
}

/// The axes each panel of `fig` is drawn with.
pub fn axes(fig: &Figure) -> Result<Vec<PanelAxes>, PlotError> {
    let value = |v: f64, log: bool| if log { 10f64.powf(v) } else { v };
    Ok(prepare(fig)?
        .iter()
        .map(|p| PanelAxes {
            x: (
                value(p.x.start, p.panel.x_log),
                value(p.x.end, p.panel.x_log),
            ),
            y: (
                value(p.y.start, p.panel.y_log),
                value(p.y.end, p.panel.y_log),
            ),
        })
        .collect())
}

/// The CSV text of a figure (what [`render`] writes): `# ` comment lines with
/// the figure title and, per panel, `# panel N: TITLE; x = X_LABEL; y = Y_LABEL`,
/// then the header `panel,series,x,y` and one row per point (panel from 1,
/// labels quoted when needed, numbers in round-trip `Display` form,
/// non-finite values as empty fields).
pub fn csv(fig: &Figure) -> String {
    let mut out = String::new();
    let title = if fig.title.is_empty() {
        &fig.name
    } else {
        &fig.title
    };
    // Writing to a String cannot fail; the results are ignored.
    let _ = writeln!(out, "# {}", one_line(title));
    for (i, p) in fig.panels.iter().enumerate() {
        let _ = writeln!(
            out,
            "# panel {}: {}; x = {}; y = {}",
            i + 1,
            one_line(&p.title),
            one_line(&p.x_label),
            one_line(&p.y_label)
        );
    }
    out.push_str("panel,series,x,y\n");
    for (i, p) in fig.panels.iter().enumerate() {
        for s in &p.series {
            let label = csv_field(&s.label);
            for k in 0..s.x.len().max(s.y.len()) {
                let _ = writeln!(
                    out,
                    "{},{},{},{}",
                    i + 1,
                    label,
                    csv_number(s.x.get(k).copied()),
                    csv_number(s.y.get(k).copied())
                );
            }
        }
    }
    out
}

// ---------------------------------------------------------------------------
// CSV helpers

fn one_line(s: &str) -> String {
    s.replace(['\r', '\n'], " ")
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn csv_number(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v}"),
        _ => String::new(),
    }
}

// ---------------------------------------------------------------------------
// Output files

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    std::fs::write(path, bytes).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Write the PNG; return each panel's plotting area (the pixels inside its axes).
pub(super) fn write_png(
    fig: &Figure,
    panels: &[PreparedPanel<'_>],
    path: &Path,
) -> Result<Vec<PixelRect>, PlotError> {
    let (text, areas) = svg::document(fig, panels);
    let size = fig.size();
    let bytes = png::rasterise(&text, size)
        .and_then(|rgb| png::encode(&rgb, size))
        .map_err(|message| PlotError::Draw {
            path: path.to_path_buf(),
            message,
        })?;
    write_file(path, &bytes)?;
    Ok(areas)
}

/// Write the SVG; return each panel's plotting area (in SVG user units, before the drawing's
/// half-pixel shift).
pub(super) fn write_svg(
    fig: &Figure,
    panels: &[PreparedPanel<'_>],
    path: &Path,
) -> Result<Vec<PixelRect>, PlotError> {
    let (text, areas) = svg::document(fig, panels);
    write_file(path, text.as_bytes())?;
    Ok(areas)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::model::{Panel, Series};
    use crate::plot::testutil::{split_csv, svg_texts, temp_dir, two_panel_figure};

    #[test]
    fn render_writes_png_svg_csv() {
        let fig = two_panel_figure();
        let dir = temp_dir("render");
        let paths = render(&fig, &dir).unwrap();
        assert_eq!(
            paths,
            vec![
                dir.join("fig_test.png"),
                dir.join("fig_test.svg"),
                dir.join("fig_test.csv")
            ]
        );
        for p in &paths {
            assert!(p.is_file(), "{} missing", p.display());
        }

        let png = std::fs::read(&paths[0]).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&png[12..16], b"IHDR");
        let w = u32::from_be_bytes(png[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(png[20..24].try_into().unwrap());
        assert_eq!((w, h), (1800, 650));

        let svg = std::fs::read_to_string(&paths[1]).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..40.min(svg.len())]);
        assert!(svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains(r#"width="1800""#) && svg.contains(r#"height="650""#));
        assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
        let texts = svg_texts(&svg);
        for text in [
            "Time t [s]",
            "Amplitude A [m]",
            "Depth Z [m]",
            "Volume V [m³]",
            "sine",
            "cosine, halved",
            "with &quot;gap&quot;",
            "exp",
            "Test figure, two panels",
            "Trig",
            "Growth",
        ] {
            assert!(
                texts.iter().any(|t| t == text),
                "SVG lacks text {text:?}: {texts:?}"
            );
        }
        // Log axis: decade labels.
        for decade in ["0.01", "1", "100"] {
            assert!(texts.iter().any(|t| t == decade), "{texts:?}");
        }

        let csv_text = std::fs::read_to_string(&paths[2]).unwrap();
        assert_eq!(csv_text, csv(&fig));
    }

    #[test]
    fn csv_layout_and_round_trip() {
        let fig = two_panel_figure();
        let text = csv(&fig);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "# Test figure, two panels");
        assert_eq!(
            lines[1],
            "# panel 1: Trig; x = Time t [s]; y = Amplitude A [m]"
        );
        assert_eq!(
            lines[2],
            "# panel 2: Growth; x = Depth Z [m]; y = Volume V [m³]"
        );
        assert_eq!(lines[3], "panel,series,x,y");
        let rows: Vec<Vec<String>> = lines[4..].iter().map(|l| split_csv(l)).collect();
        let expected: Vec<(usize, &Series)> = fig
            .panels
            .iter()
            .enumerate()
            .flat_map(|(i, p)| p.series.iter().map(move |s| (i + 1, s)))
            .collect();
        let total: usize = expected.iter().map(|(_, s)| s.x.len()).sum();
        assert_eq!(rows.len(), total);
        let mut it = rows.iter();
        for (panel, s) in expected {
            for (&x, &y) in s.x.iter().zip(&s.y) {
                let row = it.next().unwrap();
                assert_eq!(row.len(), 4, "{row:?}");
                assert_eq!(row[0], panel.to_string());
                assert_eq!(row[1], s.label);
                let parse = |f: &str| {
                    if f.is_empty() {
                        f64::NAN
                    } else {
                        f.parse::<f64>().unwrap()
                    }
                };
                let (px, py) = (parse(&row[2]), parse(&row[3]));
                assert!(px.to_bits() == x.to_bits() || (px.is_nan() && x.is_nan()));
                assert!(py.to_bits() == y.to_bits() || (py.is_nan() && !y.is_finite()));
            }
        }
        // Quoting of labels with commas and quotes.
        assert!(text.contains("\n1,\"cosine, halved\",0,0.5\n"));
        assert!(
            text.contains("\n1,\"with \"\"gap\"\"\",2,,\n")
                || text.contains(",\"with \"\"gap\"\"\",")
        );
        // The NaN is an empty field.
        assert!(
            text.lines()
                .any(|l| l.starts_with("1,\"with \"\"gap\"\"\",2,") && l.ends_with(','))
        );
    }

    #[test]
    fn unwritable_directory_names_the_path() {
        let dir = temp_dir("unwritable");
        let blocker = dir.join("a_file");
        std::fs::write(&blocker, b"not a directory").unwrap();
        let target = blocker.join("sub");
        let fig = Figure::new("f", "F").panel(Panel::new("", "x", "y"));
        let err = render(&fig, &target).unwrap_err();
        assert!(matches!(err, PlotError::Io { .. }), "{err:?}");
        assert!(
            err.to_string().contains(&target.display().to_string()),
            "{err}"
        );
        let err = render_to(&fig, &target.join("x.png")).unwrap_err();
        assert!(matches!(err, PlotError::Io { .. }), "{err:?}");
    }

    #[test]
    fn render_to_refuses_other_extensions() {
        let fig = two_panel_figure();
        let dir = temp_dir("ext");
        let err = render_to(&fig, &dir.join("out.jpg")).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("\".jpg\""), "{msg}");
        assert!(msg.contains(".png") && msg.contains(".svg"), "{msg}");
        assert!(!dir.join("out.jpg").exists());
        let err = render_to(&fig, &dir.join("noext")).unwrap_err();
        assert!(matches!(err, PlotError::Extension { .. }));
    }

    #[test]
    fn render_to_svg_has_cell_size_per_grid() {
        let p =
            || Panel::new("", "x", "y").series(Series::new("a", vec![0.0, 1.0], vec![0.0, 1.0]));
        let fig = Figure::new("grid", "")
            .columns(2)
            .panel(p())
            .panel(p())
            .panel(p());
        assert_eq!(fig.grid(), (2, 2));
        assert_eq!(fig.size(), (1800, 1300));
        let single = Figure::new("one", "").columns(3).panel(p());
        assert_eq!(single.size(), (900, 650));
        let dir = temp_dir("grid");
        let path = dir.join("grid.svg");
        render_to(&fig, &path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.contains(r#"width="1800""#) && svg.contains(r#"height="1300""#));
    }

    #[test]
    fn extreme_values_do_not_panic() {
        let p = |x: Vec<f64>, y: Vec<f64>| Panel::new("", "x", "y").series(Series::new("s", x, y));
        let fig = Figure::new("extreme", "")
            .columns(2)
            .panel(p(vec![-1e308, 1e308], vec![1e308, -1e308]))
            .panel(p(vec![5e-324, 1e-320], vec![5e-324, 5e-324]))
            .panel(p(vec![1e-300, 1e300], vec![1.0, 2.0]).log_x())
            .panel(p(vec![1.0, 2.0], vec![f64::MIN_POSITIVE, f64::MAX]).log_y());
        let dir = temp_dir("extreme");
        render(&fig, &dir).unwrap();
    }

    #[test]
    fn empty_and_degenerate_panels_render() {
        let fig = Figure::new("degenerate", "Degenerate")
            .columns(3)
            .panel(Panel::new("no series", "x", "y"))
            .panel(Panel::new("constant", "x", "y").series(Series::new(
                "c",
                vec![1.0, 2.0],
                vec![3.0, 3.0],
            )))
            .panel(
                Panel::new("all NaN", "x", "y")
                    .log_x()
                    .series(Series::new("n", vec![f64::NAN; 3], vec![f64::NAN; 3]))
                    .series(Series::new("empty", Vec::new(), Vec::new())),
            );
        let dir = temp_dir("degenerate");
        let paths = render(&fig, &dir).unwrap();
        assert_eq!(paths.len(), 3);
    }
}
