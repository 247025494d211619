//! SVG plots for reports and `motif plot`, drawn with plotters' SVG backend. Text is written as
//! SVG `<text>` for the browser to set, so no font files are read (plotters is built without
//! its `ttf` feature); label widths are estimated.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A plot that could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("plot {title:?}: {message}")]
pub struct PlotError {
    /// The plot's title.
    pub title: String,
    /// What went wrong.
    pub message: String,
}

/// A time span with a label, in seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    /// Start, seconds.
    pub start: f64,
    /// End, seconds.
    pub end: f64,
    /// The class, which sets the colour.
    pub class: String,
    /// The text written in the bar (the class and style, say).
    pub label: String,
}

/// One named curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Its name in the legend, which also sets its colour.
    pub name: String,
    /// `(x, y)` points in order of x.
    pub points: Vec<(f64, f64)>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(0x35, 0x60, 0x8f),
    RGBColor(0xc0, 0x39, 0x2b),
    RGBColor(0x2a, 0x7d, 0x3a),
    RGBColor(0x8e, 0x44, 0xad),
    RGBColor(0xd3, 0x54, 0x00),
    RGBColor(0x16, 0xa0, 0x85),
    RGBColor(0x7f, 0x8c, 0x8d),
    RGBColor(0xb7, 0x95, 0x0b),
];
const GREY: RGBColor = RGBColor(0xaa, 0xaa, 0xaa);
const FONT: &str = "sans-serif";

/// The colour of class `name` among `classes` (background is grey): the same class has the
/// same colour in every plot of a report.
pub fn colour_of(name: &str, classes: &[String]) -> RGBColor {
    if name == "background" {
        return GREY;
    }
    let i = classes
        .iter()
        .filter(|c| *c != "background")
        .position(|c| c == name)
        .unwrap_or(classes.len());
    PALETTE[i % PALETTE.len()]
}

fn failed(title: &str) -> impl Fn(&dyn std::fmt::Display) -> PlotError + '_ {
    move |e| PlotError {
        title: title.to_string(),
        message: e.to_string(),
    }
}

/// Draws into an SVG of `size` pixels and returns its text.
fn svg(
    title: &str,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<(), String>,
) -> Result<String, PlotError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| failed(title)(&e))?;
        draw(&root).map_err(|e| failed(title)(&e))?;
        root.present().map_err(|e| failed(title)(&e))?;
    }
    Ok(out)
}

fn text(size: u32, pos: Pos) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).pos(pos)
}

/// A confusion matrix: `counts[i][j]` clips of true class `rows[i]` given `columns[j]`. Each
/// cell is shaded by its share of its row and shows its count.
pub fn confusion(
    title: &str,
    rows: &[String],
    columns: &[String],
    counts: &[Vec<usize>],
) -> Result<String, PlotError> {
    let cell = 44i32;
    let left = 20 + 8 * rows.iter().map(|r| r.len()).max().unwrap_or(4) as i32;
    let top = 90i32;
    let width = (left + cell * columns.len() as i32 + 30).max(320);
    let height = top + cell * rows.len() as i32 + 50;
    svg(title, (width as u32, height as u32), |root| {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        root.draw(&Text::new(
            title.to_string(),
            (10, 18),
            text(16, Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(|x| e(&x))?;
        for (j, c) in columns.iter().enumerate() {
            let x = left + cell * j as i32 + cell / 2;
            let style =
                text(12, Pos::new(HPos::Left, VPos::Center)).transform(FontTransform::Rotate270);
            root.draw(&Text::new(c.clone(), (x, top - 6), style))
                .map_err(|x| e(&x))?;
        }
        for (i, r) in rows.iter().enumerate() {
            let y = top + cell * i as i32;
            root.draw(&Text::new(
                r.clone(),
                (left - 8, y + cell / 2),
                text(12, Pos::new(HPos::Right, VPos::Center)),
            ))
            .map_err(|x| e(&x))?;
            let total: usize = counts[i].iter().sum();
            for (j, &n) in counts[i].iter().enumerate() {
                let x = left + cell * j as i32;
                let share = if total > 0 {
                    n as f64 / total as f64
                } else {
                    0.0
                };
                let shade = RGBColor(
                    (255.0 - 202.0 * share) as u8,
                    (255.0 - 159.0 * share) as u8,
                    (255.0 - 112.0 * share) as u8,
                );
                root.draw(&Rectangle::new(
                    [(x, y), (x + cell, y + cell)],
                    shade.filled(),
                ))
                .map_err(|x| e(&x))?;
                root.draw(&Rectangle::new(
                    [(x, y), (x + cell, y + cell)],
                    RGBColor(0xdd, 0xdd, 0xdd),
                ))
                .map_err(|x| e(&x))?;
                if n > 0 {
                    let colour = if share > 0.5 { WHITE } else { BLACK };
                    let style = text(12, Pos::new(HPos::Center, VPos::Center)).color(&colour);
                    root.draw(&Text::new(
                        n.to_string(),
                        (x + cell / 2, y + cell / 2),
                        style,
                    ))
                    .map_err(|x| e(&x))?;
                }
            }
        }
        root.draw(&Text::new(
            "rows: true class; columns: predicted".to_string(),
            (10, height - 16),
            text(11, Pos::new(HPos::Left, VPos::Center)).color(&RGBColor(0x77, 0x77, 0x77)),
        ))
        .map_err(|x| e(&x))?;
        Ok(())
    })
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws `curves` (coloured by their place in `classes`) with a legend at `legend`.
fn lines<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    curves: &[Series],
    classes: &[String],
    legend: SeriesLabelPosition,
) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    for c in curves {
        let colour = colour_of(&c.name, classes);
        chart
            .draw_series(LineSeries::new(
                c.points.iter().copied(),
                colour.stroke_width(2),
            ))
            .map_err(|x| e(&x))?
            .label(c.name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(legend)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(0xcc, 0xcc, 0xcc))
        .draw()
        .map_err(|x| e(&x))
}

/// Grouped bars: for each of `labels`, one bar per series (`(name, values)`, in percent).
pub fn bars(
    title: &str,
    labels: &[String],
    series: &[(String, Vec<f64>)],
) -> Result<String, PlotError> {
    let width = (120 + 26 * labels.len() * series.len().max(1)).clamp(480, 1400) as u32;
    svg(title, (width, 380), |root| {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        let n = labels.len().max(1);
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 16))
            .margin(10)
            .x_label_area_size(110)
            .y_label_area_size(45)
            .build_cartesian_2d(0f64..n as f64, 0f64..100f64)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc("%")
            .draw()
            .map_err(|x| e(&x))?;
        let names: Vec<String> = series.iter().map(|s| s.0.clone()).collect();
        let k = series.len().max(1) as f64;
        for (s, (name, values)) in series.iter().enumerate() {
            let colour = colour_of(name, &names);
            chart
                .draw_series(values.iter().enumerate().map(|(i, &v)| {
                    let x0 = i as f64 + 0.1 + 0.8 * s as f64 / k;
                    Rectangle::new([(x0, 0.0), (x0 + 0.8 / k, v)], colour.filled())
                }))
                .map_err(|x| e(&x))?
                .label(name.clone())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled())
                });
        }
        let area = chart.plotting_area();
        for (i, label) in labels.iter().enumerate() {
            let (px, py) = area.map_coordinate(&(i as f64 + 0.5, 0.0));
            let style =
                text(12, Pos::new(HPos::Right, VPos::Center)).transform(FontTransform::Rotate270);
            root.draw(&Text::new(label.clone(), (px, py + 8), style))
                .map_err(|x| e(&x))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(0xcc, 0xcc, 0xcc))
            .draw()
            .map_err(|x| e(&x))?;
        Ok(())
    })
}

/// Curves over time above rows of labelled spans: likelihoods per class over a file with the
/// segments found (and the true ones), say. `classes` fixes the colours; `length` is the time
/// axis's end, seconds.
pub fn timeline(
    title: &str,
    classes: &[String],
    curves: &[Series],
    y_label: &str,
    rows: &[(String, Vec<Span>)],
    length: f64,
) -> Result<String, PlotError> {
    let row_height = 34u32;
    let curve_height = if curves.is_empty() { 0 } else { 300 };
    let height = 60 + curve_height + row_height * rows.len() as u32 + 40;
    svg(title, (960, height), |root| {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        let (upper, lower) = root.split_vertically(curve_height + 40);
        let length = length.max(1e-3);
        curves_panel(&upper, title, classes, curves, y_label, length)?;
        let mut chart = ChartBuilder::on(&lower)
            .margin(10)
            .margin_left(20)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(0f64..length, 0f64..rows.len().max(1) as f64)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .light_line_style(WHITE)
            .y_labels(0)
            .x_desc("seconds")
            .x_label_style((FONT, 12))
            .axis_desc_style((FONT, 12))
            .draw()
            .map_err(|x| e(&x))?;
        for (r, (_, spans)) in rows.iter().enumerate() {
            let y0 = (rows.len() - 1 - r) as f64 + 0.12;
            chart
                .draw_series(spans.iter().map(|s| {
                    Rectangle::new(
                        [(s.start, y0), (s.end, y0 + 0.76)],
                        colour_of(&s.class, classes).filled(),
                    )
                }))
                .map_err(|x| e(&x))?;
            for s in spans {
                let (px, py) = chart.plotting_area().map_coordinate(&(s.start, y0 + 0.38));
                let room = chart.plotting_area().map_coordinate(&(s.end, y0)).0 - px;
                if room > 7 * s.label.len() as i32 {
                    let style = text(11, Pos::new(HPos::Left, VPos::Center)).color(&WHITE);
                    // Backend coordinates: drawn on the whole plot, not the lower part.
                    root.draw(&Text::new(s.label.clone(), (px + 4, py), style))
                        .map_err(|x| e(&x))?;
                }
            }
        }
        for (r, (name, _)) in rows.iter().enumerate() {
            let y = (rows.len() - 1 - r) as f64 + 0.5;
            let (px, py) = chart.plotting_area().map_coordinate(&(0.0, y));
            root.draw(&Text::new(
                name.clone(),
                (px - 6, py),
                text(12, Pos::new(HPos::Right, VPos::Center)),
            ))
            .map_err(|x| e(&x))?;
        }
        Ok(())
    })
}

/// The timeline's upper panel: the curves over the stream (or the title alone, without any).
fn curves_panel(
    upper: &DrawingArea<SVGBackend, Shift>,
    title: &str,
    classes: &[String],
    curves: &[Series],
    y_label: &str,
    length: f64,
) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    if !curves.is_empty() {
        let (low, high) = curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.1))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
                (a.min(y), b.max(y))
            });
        let (low, high) = if low.is_finite() && high > low {
            (low, high)
        } else {
            (0.0, 1.0)
        };
        let mut chart = ChartBuilder::on(upper)
            .caption(title, (FONT, 16))
            .margin(10)
            .margin_left(20)
            .x_label_area_size(0)
            .y_label_area_size(50)
            .build_cartesian_2d(0f64..length, low..high)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .y_desc(y_label)
            .x_labels(0)
            .draw()
            .map_err(|x| e(&x))?;
        lines(&mut chart, curves, classes, SeriesLabelPosition::UpperLeft)?;
    } else {
        upper
            .draw(&Text::new(
                title.to_string(),
                (10, 20),
                text(16, Pos::new(HPos::Left, VPos::Center)),
            ))
            .map_err(|x| e(&x))?;
    }
    Ok(())
}

/// Curves against a shared x axis (joint angles over a cycle before and after a transform,
/// say): one panel per `(panel title, curves)`, stacked.
pub fn panels(
    title: &str,
    x_label: &str,
    y_label: &str,
    panels: &[(String, Vec<Series>)],
) -> Result<String, PlotError> {
    let panel_height = 220u32;
    let height = 40 + panel_height * panels.len().max(1) as u32;
    svg(title, (820, height), |root| {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        let (head, body) = root.split_vertically(40);
        head.draw(&Text::new(
            title.to_string(),
            (10, 20),
            text(16, Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(|x| e(&x))?;
        let areas = body.split_evenly((panels.len().max(1), 1));
        let names: Vec<String> = panels
            .iter()
            .flat_map(|p| p.1.iter().map(|s| s.name.clone()))
            .fold(Vec::new(), |mut v, n| {
                if !v.contains(&n) {
                    v.push(n);
                }
                v
            });
        for ((name, curves), area) in panels.iter().zip(&areas) {
            let points = curves.iter().flat_map(|c| c.points.iter());
            let (x0, x1, y0, y1) = points.fold(
                (
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                ),
                |(a, b, c, d), p| (a.min(p.0), b.max(p.0), c.min(p.1), d.max(p.1)),
            );
            let (x0, x1) = if x1 > x0 { (x0, x1) } else { (0.0, 1.0) };
            let pad = ((y1 - y0) * 0.08).max(1e-6);
            let (y0, y1) = if y1 >= y0 {
                (y0 - pad, y1 + pad)
            } else {
                (0.0, 1.0)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(name, (FONT, 13))
                .margin(8)
                .x_label_area_size(28)
                .y_label_area_size(50)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|x| e(&x))?;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .draw()
                .map_err(|x| e(&x))?;
            lines(&mut chart, curves, &names, SeriesLabelPosition::UpperRight)?;
        }
        Ok(())
    })
}
