//! The figures of lumen's docs, drawn with plotters (SVG: the viewer draws the text, so no
//! font library is needed) from the data files lumen's tools write: markdown tables
//! (`docs/accuracy.md`, `docs/benchmarks.md`) and lumen-bench's JSON. No figure's numbers are
//! written here: every point comes from those files.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

/// A markdown table: its header cells and its rows' cells.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The header's cells.
    pub header: Vec<String>,
    /// The rows' cells (a row may have fewer cells than the header).
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// The index of the column named `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

fn cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|').trim_end_matches('|');
    inner.split('|').map(|c| c.trim().to_string()).collect()
}

fn is_separator(line: &str) -> bool {
    let c = cells(line);
    !c.is_empty()
        && c.iter()
            .all(|c| !c.is_empty() && c.chars().all(|ch| "-:".contains(ch)))
}

/// Every table of a markdown text. A table starts at a row followed by a separator row, or at
/// a row whose first cell is `scene` or `peer` (lumen-bench appends the peers' table, header
/// and all, to its own).
pub fn tables(markdown: &str) -> Vec<Table> {
    let lines: Vec<&str> = markdown.lines().collect();
    let mut out: Vec<Table> = Vec::new();
    let mut in_table = false;
    for (i, line) in lines.iter().enumerate() {
        if !line.trim_start().starts_with('|') {
            in_table = false;
            continue;
        }
        if is_separator(line) {
            continue;
        }
        let row = cells(line);
        let next_is_separator = lines.get(i + 1).is_some_and(|l| is_separator(l));
        let named_header = matches!(row.first().map(String::as_str), Some("scene" | "peer"));
        if !in_table || next_is_separator || named_header {
            out.push(Table {
                header: row,
                rows: Vec::new(),
            });
            in_table = true;
        } else if let Some(t) = out.last_mut() {
            if !t.rows.contains(&row) {
                t.rows.push(row);
            }
        }
    }
    out
}

/// The leading number of a cell (`0.004 load + ...` → 0.004, `+79 BVH` → 79).
pub fn number(cell: &str) -> Option<f64> {
    let s = cell.trim().trim_start_matches('+');
    let end = s
        .find(|c: char| !(c.is_ascii_digit() || ".eE-".contains(c)))
        .unwrap_or(s.len());
    s.get(..end)?.parse().ok()
}

/// One plotted series: a name, a colour, a marker, whether its points are joined, the points.
struct Series {
    name: String,
    color: RGBColor,
    marker: Marker,
    joined: bool,
    points: Vec<(f64, f64)>,
}

#[derive(Clone, Copy)]
enum Marker {
    Disc,
    Ring,
    Triangle,
    Cross,
    Square,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// The range of the points along one axis, widened so that no point sits on the frame: by a
/// factor on a log axis, by a share of the span on a linear one.
fn range(values: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold(None, |acc: Option<(f64, f64)>, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })?;
    if log {
        Some((lo / 1.6, hi * 1.6))
    } else {
        let pad = ((hi - lo) * 0.08).max(hi.abs() * 0.05).max(1e-9);
        Some(((lo - pad).min(0.0), hi + pad))
    }
}

/// Axis and caption texts of one figure.
struct Labels<'a> {
    caption: &'a str,
    x: &'a str,
    y: &'a str,
}

fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    marker: Marker,
    color: RGBColor,
) -> Result<(), String> {
    let (x, y) = at;
    match marker {
        Marker::Disc => area.draw(&Circle::new(at, 5, color.filled())),
        Marker::Ring => area.draw(&Circle::new(at, 5, color.stroke_width(2))),
        Marker::Triangle => area.draw(&TriangleMarker::new(at, 6, color.filled())),
        Marker::Cross => area.draw(&Cross::new(at, 5, color.stroke_width(2))),
        Marker::Square => area.draw(&Rectangle::new(
            [(x - 4, y - 4), (x + 4, y + 4)],
            color.filled(),
        )),
    }
    .map_err(err)
}

/// Draws `series` into an SVG at `path`, with log or linear axes.
fn figure(
    path: &Path,
    labels: &Labels,
    series: &[Series],
    log_x: bool,
    log_y: bool,
    extra: Option<&dyn Fn(f64) -> f64>,
) -> Result<(), String> {
    let all = || series.iter().flat_map(|s| s.points.iter().copied());
    let (x0, x1) = range(all().map(|p| p.0), log_x).ok_or("no points")?;
    let (y0, y1) = range(all().map(|p| p.1), log_y).ok_or("no points")?;
    let root = SVGBackend::new(path, (1000, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (left, right) = root.split_horizontally(700);
    let mut builder = ChartBuilder::on(&left);
    builder
        .caption(labels.caption, ("sans-serif", 20))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72);
    // The four axis kinds are four chart types; one macro body draws them all alike.
    macro_rules! draw {
        ($x:expr, $y:expr) => {{
            let mut chart = builder.build_cartesian_2d($x, $y).map_err(err)?;
            chart
                .configure_mesh()
                .x_desc(labels.x)
                .y_desc(labels.y)
                .x_label_formatter(&|v| short(*v))
                .y_label_formatter(&|v| short(*v))
                .label_style(("sans-serif", 14))
                .axis_desc_style(("sans-serif", 16))
                .light_line_style(WHITE)
                .bold_line_style(RGBColor(225, 225, 225))
                .draw()
                .map_err(err)?;
            if let Some(f) = extra {
                let steps = 64;
                let line: Vec<(f64, f64)> = (0..=steps)
                    .map(|i| x0 + (x1 - x0) * i as f64 / steps as f64)
                    .map(|x| (x, f(x)))
                    .filter(|p| p.1 >= y0 && p.1 <= y1)
                    .collect();
                chart
                    .draw_series(LineSeries::new(
                        line,
                        RGBColor(120, 120, 120).stroke_width(1),
                    ))
                    .map_err(err)?
                    .label("least-squares line")
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], RGBColor(120, 120, 120))
                    });
            }
            for s in series {
                let color = s.color;
                if s.joined {
                    chart
                        .draw_series(LineSeries::new(s.points.clone(), color.stroke_width(2)))
                        .map_err(err)?;
                }
                for p in &s.points {
                    draw_marker(&root, chart.backend_coord(p), s.marker, color)?;
                }
            }
        }};
    }
    match (log_x, log_y) {
        (true, true) => draw!((x0..x1).log_scale(), (y0..y1).log_scale()),
        (true, false) => draw!((x0..x1).log_scale(), y0..y1),
        (false, true) => draw!(x0..x1, (y0..y1).log_scale()),
        (false, false) => draw!(x0..x1, y0..y1),
    }
    legend(&right, series, extra.is_some())?;
    root.present().map_err(err)
}

/// The legend, one entry per series (and the fitted line), in its own panel right of the chart.
fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[Series],
    fitted: bool,
) -> Result<(), String> {
    let style = ("sans-serif", 13).into_font().color(&BLACK);
    let mut y = 60;
    let mut entry = |line: Option<RGBColor>, marker: Option<(Marker, RGBColor)>, text: &str| {
        if let Some(c) = line {
            area.draw(&PathElement::new(vec![(6, y), (34, y)], c.stroke_width(2)))
                .map_err(err)?;
        }
        if let Some((m, c)) = marker {
            draw_marker(area, (20, y), m, c)?;
        }
        area.draw(&Text::new(text.to_string(), (42, y - 7), style.clone()))
            .map_err(err)?;
        y += 22;
        Ok::<(), String>(())
    };
    for s in series {
        entry(
            s.joined.then_some(s.color),
            Some((s.marker, s.color)),
            &s.name,
        )?;
    }
    if fitted {
        entry(Some(RGBColor(120, 120, 120)), None, "least-squares line")?;
    }
    Ok(())
}

/// A tick label: `10k`, `1M`, `0.05`, `2` (three significant digits at most, no trailing zeros).
pub fn short(v: f64) -> String {
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    let a = v.abs();
    if a >= 1e6 {
        format!("{}M", trim(format!("{:.2}", v / 1e6)))
    } else if a >= 1e3 {
        format!("{}k", trim(format!("{:.2}", v / 1e3)))
    } else if a == 0.0 {
        "0".to_string()
    } else {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        trim(format!("{v:.decimals$}"))
    }
}

/// The speed-against-error figure from lumen-accuracy's table (`docs/accuracy.md`): render
/// time against RMSE, log-log, one colour per scene; uniform sampling (spp 1, 4, 16) joined,
/// adaptive settings as triangles (f32) or crosses (f64).
pub fn accuracy(markdown: &str, path: &Path) -> Result<(), String> {
    let table = tables(markdown)
        .into_iter()
        .find(|t| t.column("RMSE").is_some() && t.column("time (s)").is_some())
        .ok_or("no table with `time (s)` and `RMSE` columns")?;
    let col = |n: &str| table.column(n).ok_or(format!("no column {n}"));
    let (scene, setting, time, rmse) = (
        col("scene")?,
        col("setting")?,
        col("time (s)")?,
        col("RMSE")?,
    );
    let mut scenes: Vec<String> = Vec::new();
    for r in &table.rows {
        if let Some(s) = r.get(scene) {
            if !scenes.contains(s) {
                scenes.push(s.clone());
            }
        }
    }
    let mut series = Vec::new();
    for (k, name) in scenes.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        for precision in ["f32", "f64"] {
            for adaptive in [false, true] {
                let mut points: Vec<(f64, f64)> = table
                    .rows
                    .iter()
                    .filter(|r| r.get(scene) == Some(name))
                    .filter(|r| {
                        r.get(setting).is_some_and(|s| {
                            s.starts_with(precision) && s.contains("adaptive") == adaptive
                        })
                    })
                    .filter_map(|r| Some((number(r.get(time)?)?, number(r.get(rmse)?)?)))
                    .collect();
                if points.is_empty() {
                    continue;
                }
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                let (marker, kind) = match (precision, adaptive) {
                    ("f32", false) => (Marker::Disc, "spp 1/4/16"),
                    ("f32", true) => (Marker::Triangle, "adaptive"),
                    (_, false) => (Marker::Ring, "spp 1/4/16"),
                    (_, true) => (Marker::Cross, "adaptive"),
                };
                series.push(Series {
                    name: format!("{name} {precision} {kind}"),
                    color,
                    marker,
                    joined: !adaptive,
                    points,
                });
            }
        }
    }
    let labels = Labels {
        caption: "Speed against error (lumen-accuracy, against a 256-spp f64 reference)",
        x: "render time (s), log scale",
        y: "RMSE against the reference, log scale",
    };
    figure(path, &labels, &series, true, true, None)
}

/// Triangle counts of lumen-bench's scenes, from its table (`scene` and `prims` columns).
fn prims_of(tables: &[Table]) -> Vec<(String, f64)> {
    tables
        .iter()
        .filter(|t| t.column("scene") == Some(0) && t.column("prims").is_some())
        .flat_map(|t| {
            let (s, p) = (0, t.column("prims").unwrap_or(1));
            t.rows
                .iter()
                .filter_map(move |r| Some((r.get(s)?.clone(), number(r.get(p)?)?)))
        })
        .collect()
}

/// The blob rows of lumen-bench's table: (triangles, value of `column`).
fn bench_points(tables: &[Table], column: &str) -> Vec<(f64, f64)> {
    let mut points: Vec<(f64, f64)> = tables
        .iter()
        .filter(|t| t.column("scene") == Some(0) && t.column("prims").is_some())
        .flat_map(|t| {
            let (p, c) = (t.column("prims"), t.column(column));
            t.rows.iter().filter_map(move |r| {
                if !r.first()?.starts_with("blob_") {
                    return None;
                }
                Some((number(r.get(p?)?)?, number(r.get(c?)?)?))
            })
        })
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points
}

/// The peers' rows whose `peer` cell starts with `who`: (triangles of the scene in lumen-bench's
/// table, value of `column`).
fn peer_points(tables: &[Table], who: &str, column: &str) -> Vec<(f64, f64)> {
    let prims = prims_of(tables);
    let mut points: Vec<(f64, f64)> = tables
        .iter()
        .filter(|t| t.column("peer") == Some(0))
        .flat_map(|t| {
            let (s, c) = (t.column("scene"), t.column(column));
            let prims = &prims;
            t.rows.iter().filter_map(move |r| {
                if !r.first()?.starts_with(who) {
                    return None;
                }
                let scene = r.get(s?)?;
                let n = prims.iter().find(|(name, _)| name == scene)?.1;
                Some((n, number(r.get(c?)?)?))
            })
        })
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points.dedup();
    points
}

fn line(name: &str, k: usize, marker: Marker, points: Vec<(f64, f64)>) -> Series {
    Series {
        name: name.to_string(),
        color: PALETTE[k % PALETTE.len()],
        marker,
        joined: true,
        points,
    }
}

/// Where a line of a figure against triangle count takes its points in `docs/benchmarks.md`.
#[derive(Clone, Copy)]
enum Column {
    /// A column of lumen-bench's blob rows.
    Bench(&'static str),
    /// A column of one program's rows in the peers' blocks.
    Peer(&'static str, &'static str),
}

/// A log-log figure against triangle count: one joined line per `(name, colour, marker,
/// column)`, those without points left out.
fn against_triangles(
    markdown: &str,
    path: &Path,
    lines: &[(&str, usize, Marker, Column)],
    caption: &str,
    y: &str,
) -> Result<(), String> {
    let t = tables(markdown);
    let series: Vec<Series> = (lines.iter())
        .map(|&(name, k, marker, column)| {
            let points = match column {
                Column::Bench(column) => bench_points(&t, column),
                Column::Peer(who, column) => peer_points(&t, who, column),
            };
            line(name, k, marker, points)
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    let labels = Labels {
        caption,
        x: "triangles, log scale",
        y,
    };
    figure(path, &labels, &series, true, true, None)
}

/// Render time against triangle count (log-log) from `docs/benchmarks.md`: lumen-bench's blob
/// scenes (render, and the whole run: load, build, render, write) and the peers' blocks
/// (POV-Ray's render and whole process, Embree's trace-only time, lumen's render).
pub fn render_time(markdown: &str, path: &Path) -> Result<(), String> {
    use Column::{Bench, Peer};
    // A table, one series a line.
    #[rustfmt::skip]
    let lines = [
        ("lumen render (lumen-bench)", 0, Marker::Disc, Bench("render s")),
        ("lumen load + build + render + write", 0, Marker::Ring, Bench("total s")),
        ("lumen render (peers' block)", 4, Marker::Square, Peer("lumen", "render s")),
        ("POV-Ray render", 1, Marker::Disc, Peer("POV-Ray", "render s")),
        ("POV-Ray whole process", 1, Marker::Ring, Peer("POV-Ray", "whole process s")),
        ("Embree trace only (no shading)", 2, Marker::Triangle, Peer("Embree", "render s")),
    ];
    let caption = "Render time against triangle count (1920x1080, 3 lights; docs/benchmarks.md)";
    against_triangles(markdown, path, &lines, caption, "seconds, log scale")
}

/// Peak memory against triangle count (log-log) from `docs/benchmarks.md`: lumen-bench's
/// children, the peers' `lumen render` and POV-Ray processes, and Embree's BVH (its process is
/// not measured, only what its BVH adds).
pub fn peak_memory(markdown: &str, path: &Path) -> Result<(), String> {
    use Column::{Bench, Peer};
    // A table, one series a line.
    #[rustfmt::skip]
    let lines = [
        ("lumen (lumen-bench child)", 0, Marker::Disc, Bench("peak MB")),
        ("lumen render process (peers' block)", 4, Marker::Square, Peer("lumen", "peak RSS MB")),
        ("POV-Ray process", 1, Marker::Disc, Peer("POV-Ray", "peak RSS MB")),
        ("Embree: its BVH only", 2, Marker::Triangle, Peer("Embree", "peak RSS MB")),
    ];
    let caption = "Peak memory against triangle count (docs/benchmarks.md)";
    let y = "MB (peak resident set), log scale";
    against_triangles(markdown, path, &lines, caption, y)
}

/// The least-squares line `y = a + b x` through the points: (a, b).
pub fn fit(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / n, sy / n);
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (points.len() >= 2 && sxx > 0.0).then(|| (my - sxy / sxx * mx, sxy / sxx))
}

/// Render time against the number of lights from lumen-bench's JSON of the light sweep
/// (`lights_8` ... `lights_64`: the same scene with 8 to 64 point lights), with the
/// least-squares line, whose slope (the cost of one light) the caption gives.
pub fn lights(json: &str, path: &Path) -> Result<(), String> {
    let rows: serde_json::Value = serde_json::from_str(json).map_err(err)?;
    let rows = rows
        .as_array()
        .ok_or("expected a JSON array of lumen-bench rows")?;
    let mut points: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| {
            let scene = r.get("scene")?.as_str()?;
            let lights: f64 = scene.strip_prefix("lights_")?.parse().ok()?;
            Some((lights, r.get("render_s")?.as_f64()?))
        })
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (a, b) = fit(&points).ok_or("fewer than two light counts")?;
    let caption = format!(
        "Render time against lights (1920x1080): {:.0} ms per light, {:.0} ms without",
        b * 1000.0,
        a * 1000.0
    );
    let labels = Labels {
        caption: &caption,
        x: "point lights",
        y: "render seconds",
    };
    let series = [line(
        "lumen render (lumen-bench, lights_N)",
        0,
        Marker::Disc,
        points,
    )];
    let fitted = move |x: f64| a + b * x;
    figure(path, &labels, &series, false, false, Some(&fitted))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_split_at_headers_and_skip_repeated_rows() {
        let md = "text\n| scene | prims |\n|---|---|\n| a | 10 |\n| peer | scene |\n| P | a |\n| P | a |\n\n| x |\n|---|\n| 1 |\n";
        let t = tables(md);
        assert_eq!(t.len(), 3);
        assert_eq!(t[0].header, ["scene", "prims"]);
        assert_eq!(t[0].rows, [["a", "10"]]);
        assert_eq!(t[1].header, ["peer", "scene"]);
        assert_eq!(t[1].rows, [["P", "a"]]);
        assert_eq!(t[2].rows, [["1"]]);
    }

    #[test]
    fn numbers_lead_their_cells() {
        assert_eq!(number("0.004 load + 0.009 build"), Some(0.004));
        assert_eq!(number("+79 BVH"), Some(79.0));
        assert_eq!(number("1.13e-2"), Some(0.0113));
        assert_eq!(number("-"), None);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(short(10_000.0), "10k");
        assert_eq!(short(4_000_000.0), "4M");
        assert_eq!(short(0.05), "0.05");
        assert_eq!(short(0.001), "0.001");
        assert_eq!(short(2.0), "2");
        assert_eq!(short(30.0), "30");
    }

    #[test]
    fn the_fit_recovers_a_line() {
        // y = 0.5 + 0.25 x through four exact points.
        let p = [(8.0, 2.5), (16.0, 4.5), (32.0, 8.5), (64.0, 16.5)];
        assert_eq!(fit(&p), Some((0.5, 0.25)));
    }
}
