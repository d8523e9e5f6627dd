//! The picture's promise, checked in both encodings: no curve leaves its panel, whatever its
//! data (outliers, NaN and infinite gaps, spikes, markers on and beyond the border).

use crate::plot::model::{Dash, Figure, Legend, PALETTE, Panel, Series};
use crate::plot::output::{write_png, write_svg};
use crate::plot::prepare::prepare;
use crate::plot::testutil::temp_dir;

/// The palette colours of the three series that try to leave the left panel.
const COLOURS: [usize; 3] = [5, 2, 3]; // vermillion, sky blue, bluish green

/// Two panels side by side. The left one has fixed axes (x 0..10, y -1..1) and three
/// series that leave it every way they can: a wide solid line of noise (sharp turns at
/// every point, beyond the axes) with outliers (1e6, -1e300), NaN and infinite gaps, and
/// x beyond both ends; a dashed line of steep spikes to 50; markers on and beyond the
/// border. The right one, its neighbour, is drawn in black and grey only.
fn outliers() -> Figure {
    let n = 401;
    let x: Vec<f64> = (0..n).map(|i| -1.0 + 12.0 * f64::from(i) / 400.0).collect();
    let noise: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(i, &t)| match i % 40 {
            7 => 1e6,
            13 => -1e300,
            21 => f64::NAN,
            29 => f64::INFINITY,
            _ => 0.9 * (3.0 * t).sin() + if i % 2 == 0 { 0.6 } else { -0.6 },
        })
        .collect();
    let spikes: Vec<f64> = (0..n)
        .map(|i| {
            if i % 10 == 5 {
                50.0
            } else {
                0.95 - 0.001 * f64::from(i)
            }
        })
        .collect();
    let border = Series::new(
        "markers on the border",
        vec![0.0, 10.0, 5.0, 10.2, 5.0, -0.3, 2.0],
        vec![-1.0, 1.0, 1.03, 0.0, 0.5, 0.2, -1.2],
    );
    let zigzag: Vec<f64> = (0..n).map(|i| f64::from(i % 2) * 1e3).collect();
    Figure::new("clipping", "Clipping")
        .columns(2)
        .panel(
            Panel::new("Outliers", "x [-]", "y [-]")
                .x_range(0.0, 10.0)
                .y_range(-1.0, 1.0)
                .legend(Legend::LowerLeft)
                .series(
                    Series::new("noise", x.clone(), noise)
                        .color(COLOURS[0])
                        .width(4),
                )
                .series(
                    Series::new("spikes", x.clone(), spikes)
                        .color(COLOURS[1])
                        .dash(Dash::Dashed),
                )
                .series(border.color(COLOURS[2]).markers()),
        )
        .panel(
            Panel::new("Neighbour", "x [-]", "y [-]")
                .series(Series::new("zigzag", x.clone(), zigzag).color(0))
                .series(Series::new("grey", x, vec![500.0; n as usize]).color(7)),
        )
}

/// The RGB pixels of a PNG: width, height, rows of `3 * width` bytes.
fn decode(path: &std::path::Path) -> (usize, usize, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    (info.width as usize, info.height as usize, buf)
}

#[test]
fn no_pixel_of_a_curve_lies_outside_its_panel() {
    let fig = outliers();
    let path = temp_dir("clip-png").join("clipping.png");
    let areas = write_png(&fig, &prepare(&fig).unwrap(), &path).unwrap();
    let a = areas[0];
    let (w, h, rgb) = decode(&path);
    let px = |x: i32, y: i32| {
        let k = 3 * (usize::try_from(y).unwrap() * w + usize::try_from(x).unwrap());
        (rgb[k], rgb[k + 1], rgb[k + 2])
    };
    // The area is the inside of the axes: the axis lines run just outside it.
    assert_eq!(px(a.x0 - 1, (a.y0 + a.y1) / 2), (0, 0, 0), "{a:?}");
    assert_eq!(px((a.x0 + a.x1) / 2, a.y1 + 1), (0, 0, 0), "{a:?}");
    assert!(a.x1 - a.x0 > 600 && a.y1 - a.y0 > 400, "{a:?}");
    // Everything else in the figure is black, white or grey (text, axes, grid, the
    // neighbour's curves), so a coloured pixel outside the area is a curve that leaked,
    // at full strength or blended.
    let mut leaks = Vec::new();
    let mut inside = [0usize; 3];
    for y in 0..i32::try_from(h).unwrap() {
        for x in 0..i32::try_from(w).unwrap() {
            let c = px(x, y);
            if c.0 == c.1 && c.1 == c.2 {
                continue;
            }
            if !a.contains((x, y)) {
                leaks.push((x, y, c));
            }
            for (k, &colour) in COLOURS.iter().enumerate() {
                if c == PALETTE[colour] {
                    inside[k] += 1;
                }
            }
        }
    }
    assert!(
        leaks.is_empty(),
        "{} coloured pixels outside the panel's area {a:?}, e.g. {:?}",
        leaks.len(),
        &leaks[..leaks.len().min(5)]
    );
    // The series were drawn (not clipped away whole).
    assert!(inside.iter().all(|&n| n > 100), "{inside:?}");
}

/// `(name, attributes)` of each tag of an SVG text, closing tags as `/name`.
fn svg_elements(svg: &str) -> Vec<(String, Vec<(String, String)>)> {
    svg.split('<')
        .skip(1)
        .map(|t| {
            let t = &t[..t.find('>').unwrap_or(t.len())];
            let name = t.split_whitespace().next().unwrap_or("").to_string();
            let mut attrs = Vec::new();
            let mut rest = &t[name.len()..];
            while let Some(eq) = rest.find("=\"") {
                let key = rest[..eq].trim().to_string();
                let after = &rest[eq + 2..];
                let end = after.find('"').unwrap();
                attrs.push((key, after[..end].to_string()));
                rest = &after[end + 1..];
            }
            (name, attrs)
        })
        .collect()
}

#[test]
fn every_svg_point_of_a_curve_lies_inside_its_panel_under_its_clip_path() {
    let fig = outliers();
    let path = temp_dir("clip-svg").join("clipping.svg");
    let areas = write_svg(&fig, &prepare(&fig).unwrap(), &path).unwrap();
    let a = areas[0];
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(
        !svg.contains("vbs-clip-marker"),
        "a clip marker is left in the SVG"
    );
    let hex = |k: usize| {
        let (r, g, b) = PALETTE[k];
        format!("#{r:02X}{g:02X}{b:02X}")
    };
    let inside = |x: f64, y: f64, margin: f64| {
        x >= f64::from(a.x0) + margin
            && x <= f64::from(a.x1) - margin
            && y >= f64::from(a.y0) + margin
            && y <= f64::from(a.y1) - margin
    };
    let num = |s: &str| s.parse::<f64>().unwrap();
    // The clip path's rectangle covers the area's pixels (each pixel x spans x ± 0.5).
    let expected_clip = [
        f64::from(a.x0) - 0.5,
        f64::from(a.y0) - 0.5,
        f64::from(a.x1 - a.x0 + 1),
        f64::from(a.y1 - a.y0 + 1),
    ];
    let mut clips: Vec<(String, [f64; 4])> = Vec::new();
    let mut in_clip_path: Option<String> = None;
    let mut group: Vec<Option<String>> = Vec::new();
    let mut seen = [0usize; 3];
    for (name, attrs) in svg_elements(&svg) {
        let get = |k: &str| attrs.iter().find(|(n, _)| n == k).map(|(_, v)| v.as_str());
        match name.as_str() {
            "clipPath" => in_clip_path = get("id").map(String::from),
            "/clipPath" => in_clip_path = None,
            "rect" if in_clip_path.is_some() => {
                let r = ["x", "y", "width", "height"].map(|k| num(get(k).unwrap()));
                clips.push((in_clip_path.clone().unwrap(), r));
            }
            "g" => group.push(get("clip-path").map(String::from)),
            "/g" => {
                group.pop();
            }
            _ => {}
        }
        let Some(k) = COLOURS
            .iter()
            .position(|&c| attrs.iter().any(|(_, v)| *v == hex(c)))
        else {
            continue;
        };
        seen[k] += 1;
        // In the legend (drawn after the curves, outside any group) or clipped to the area.
        let clip = group.iter().flatten().next_back();
        if let Some(clip) = clip {
            let id = clip.trim_start_matches("url(#").trim_end_matches(')');
            let rect = clips.iter().find(|(i, _)| i == id).map(|(_, r)| *r);
            assert_eq!(rect, Some(expected_clip), "<{name}> under {clip}");
        }
        match name.as_str() {
            "polyline" | "polygon" => {
                for p in get("points").unwrap().split_whitespace() {
                    let (x, y) = p.split_once(',').unwrap();
                    assert!(
                        inside(num(x), num(y), 0.0),
                        "{name} point {p} outside {a:?}"
                    );
                }
                if clip.is_none() {
                    // Only legend swatches are unclipped: short and inside the area.
                    let half = get("stroke-width").map_or(0.0, |w| num(w) / 2.0);
                    for p in get("points").unwrap().split_whitespace() {
                        let (x, y) = p.split_once(',').unwrap();
                        assert!(inside(num(x), num(y), half), "unclipped {name} at {p}");
                    }
                }
            }
            "circle" => {
                let [x, y, r] = ["cx", "cy", "r"].map(|k| num(get(k).unwrap()));
                assert!(inside(x, y, r), "circle at ({x}, {y}) r {r} outside {a:?}");
            }
            other => panic!("a curve drawn as <{other}>: {attrs:?}"),
        }
    }
    assert!(seen.iter().all(|&n| n > 0), "{seen:?}");
    assert_eq!(clips.len(), 2, "one clip path per panel: {clips:?}");
}
