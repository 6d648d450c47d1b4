//! `lm run --plot FILE.svg` (cli.md): the run's trace drawn as charts —
//! joint positions and speeds against time, the speed of ROBOT(i)'s origin
//! (the TCP), and the path seen from above (x, y), from the front (x, z)
//! and from the side (y, z), each view at equal scale (as many mm per
//! pixel across as up). Built from the trace rows, one colour per joint or
//! robot. The joint limits are dashed lines in the position chart, and
//! each motion's start a vertical line marked with its LM line (`l.12`)
//! in the charts against time; these are SVG elements of their own
//! (`class="limit"`, `class="motion-start"`), added after plotters' charts
//! since plotters draws no dashes.

use crate::executive::TraceRow;
use crate::math::Real;
use plotters::prelude::*;

/// Why the charts could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("there is no trace to plot (no robot moved)")]
    Empty,
    #[error("drawing the charts: {reason}")]
    Draw { reason: String },
}

fn draw_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw {
        reason: format!("{e:?}"),
    }
}

/// What the charts show beside the trace.
#[derive(Clone, Debug, Default)]
pub struct PlotOptions {
    /// Per robot (ROBOT(1) first), per joint: (min, max) [rad | mm];
    /// infinite limits (continuous joints) are not drawn.
    pub limits: Vec<Vec<(Real, Real)>>,
}

impl PlotOptions {
    /// The limits of the cell's robots.
    pub fn of_cell(cell: &crate::cell::Cell) -> PlotOptions {
        PlotOptions {
            limits: cell
                .robots
                .iter()
                .map(|r| {
                    r.arm
                        .chain
                        .joints
                        .iter()
                        .map(|j| (j.limits.min, j.limits.max))
                        .collect()
                })
                .collect(),
        }
    }
}

/// What a panel adds to its chart, in data coordinates.
#[derive(Default)]
struct Marks {
    /// Horizontal dashed lines: (y, series index for the colour, label).
    hlines: Vec<(Real, usize, String)>,
    /// Vertical lines: (x, label).
    vlines: Vec<(Real, String)>,
    /// The x and y axes at the same scale [data unit per px].
    equal_scale: bool,
}

/// Margin and label sizes of a panel [px]: fixed, so that the plotting
/// area's size is known before the chart is built.
const MARGIN: u32 = 10;
const X_LABELS: u32 = 35;
const Y_LABELS: u32 = 55;

/// `xs` and `ys` widened about their middles so that a unit takes as many
/// pixels across as up in a plotting area of `(width, height)` px.
fn equal_scale(
    xs: std::ops::Range<Real>,
    ys: std::ops::Range<Real>,
    (width, height): (u32, u32),
) -> (std::ops::Range<Real>, std::ops::Range<Real>) {
    let (w, h) = (width.max(1) as Real, height.max(1) as Real);
    let per_px = ((xs.end - xs.start) / w).max((ys.end - ys.start) / h);
    let widen = |r: std::ops::Range<Real>, px: Real| {
        let mid = 0.5 * (r.start + r.end);
        (mid - 0.5 * per_px * px)..(mid + 0.5 * per_px * px)
    };
    (widen(xs, w), widen(ys, h))
}

/// Size of the whole picture [px].
const SIZE: (u32, u32) = (1200, 1200);

/// The range of `values` with a margin, never empty.
fn range(values: impl Iterator<Item = Real>) -> std::ops::Range<Real> {
    let (lo, hi) = values.fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.05).max(1e-6);
    (lo - pad)..(hi + pad)
}

/// Labelled lines of one chart: (label, points).
type Series = Vec<(String, Vec<(Real, Real)>)>;

/// One chart: `series` of (label, points) in a panel, with `marks`; the
/// SVG elements of the marks are returned.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    series: &Series,
    marks: &Marks,
) -> Result<String, PlotError> {
    let xs = range(series.iter().flat_map(|s| s.1.iter().map(|p| p.0)));
    let ys = range(
        series
            .iter()
            .flat_map(|s| s.1.iter().map(|p| p.1))
            .chain(marks.hlines.iter().map(|h| h.0)),
    );
    let titled = area.titled(title, ("sans-serif", 18)).map_err(draw_err)?;
    let (xs, ys) = if marks.equal_scale {
        // the plotting area: the titled area less margins and labels
        let (w, h) = titled.dim_in_pixel();
        let plot = (
            w.saturating_sub(2 * MARGIN + Y_LABELS),
            h.saturating_sub(2 * MARGIN + X_LABELS),
        );
        equal_scale(xs, ys, plot)
    } else {
        (xs, ys)
    };
    let mut chart = ChartBuilder::on(&titled)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(xs.clone(), ys.clone())
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
        .map_err(draw_err)?;
    for (i, (label, points)) in series.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(points.iter().copied(), colour))
            .map_err(draw_err)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], colour));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(draw_err)?;
    let mut out = String::new();
    for (y, i, label) in &marks.hlines {
        let (x0, py) = chart.backend_coord(&(xs.start, *y));
        let (x1, _) = chart.backend_coord(&(xs.end, *y));
        let (r, g, b) = Palette99::pick(*i).to_rgba().rgb();
        out.push_str(&format!(
            "<line class=\"limit\" x1=\"{x0}\" y1=\"{py}\" x2=\"{x1}\" y2=\"{py}\" stroke=\"#{r:02X}{g:02X}{b:02X}\" stroke-width=\"1\" stroke-dasharray=\"6 4\"><title>{label}</title></line>\n"
        ));
    }
    for (x, label) in &marks.vlines {
        let (px, y0) = chart.backend_coord(&(*x, ys.end));
        let (_, y1) = chart.backend_coord(&(*x, ys.start));
        out.push_str(&format!(
            "<line class=\"motion-start\" x1=\"{px}\" y1=\"{y0}\" x2=\"{px}\" y2=\"{y1}\" stroke=\"#888888\" stroke-width=\"1\"/>\n\
             <text class=\"motion-start\" x=\"{}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"11\" fill=\"#555555\">{label}</text>\n",
            px + 2,
            y0 + 11
        ));
    }
    Ok(out)
}

/// The charts of `rows` as an SVG document.
pub fn svg(rows: &[TraceRow], options: &PlotOptions) -> Result<String, PlotError> {
    if rows.is_empty() {
        return Err(PlotError::Empty);
    }
    let robots = rows.iter().map(|r| r.robot).max().unwrap_or(1);
    let joints = rows.iter().map(|r| r.q.len()).max().unwrap_or(0);
    let of = |robot: u32| rows.iter().filter(move |r| r.robot == robot);
    let name = |robot: u32, what: String| match robots {
        1 => what,
        _ => format!("robot {robot} {what}"),
    };
    let mut positions: Series = Vec::new();
    let mut speeds: Series = Vec::new();
    let mut tcp: Series = Vec::new();
    let mut views: [Series; 3] = Default::default();
    let mut limits = Marks::default();
    let mut starts: Vec<(Real, String)> = Vec::new();
    for robot in 1..=robots {
        // a motion starts where its number changes
        let mut last = None;
        for r in of(robot) {
            if last != Some(r.segment) {
                starts.push((r.t, name(robot, format!("l.{}", r.line))));
                last = Some(r.segment);
            }
        }
        for j in 0..joints {
            let pick = |f: fn(&TraceRow) -> &Vec<Real>| -> Vec<(Real, Real)> {
                of(robot)
                    .filter_map(|r| f(r).get(j).map(|v| (r.t, *v)))
                    .collect()
            };
            let limit = options
                .limits
                .get(robot as usize - 1)
                .and_then(|l| l.get(j));
            if let Some(&(lo, hi)) = limit {
                for (v, which) in [(lo, "min"), (hi, "max")] {
                    if v.is_finite() {
                        let shown = (v * 1e4).round() / 1e4;
                        let label = name(robot, format!("q{} {which} {shown}", j + 1));
                        limits.hlines.push((v, positions.len(), label));
                    }
                }
            }
            positions.push((name(robot, format!("q{}", j + 1)), pick(|r| &r.q)));
            speeds.push((name(robot, format!("q̇{}", j + 1)), pick(|r| &r.qd)));
        }
        let mine: Vec<&TraceRow> = of(robot).collect();
        let speed = mine
            .windows(2)
            .filter(|w| w[1].t > w[0].t)
            .map(|w| {
                let d: Real = (0..3)
                    .map(|k| (w[1].pose[k] - w[0].pose[k]).powi(2))
                    .sum::<Real>()
                    .sqrt();
                (0.5 * (w[0].t + w[1].t), d / (w[1].t - w[0].t))
            })
            .collect();
        tcp.push((name(robot, "|v|".into()), speed));
        for (v, (a, b)) in views.iter_mut().zip([(0, 1), (0, 2), (1, 2)]) {
            v.push((
                name(robot, "ROBOT".into()),
                mine.iter().map(|r| (r.pose[a], r.pose[b])).collect(),
            ));
        }
    }
    let motions = Marks {
        vlines: starts,
        ..Marks::default()
    };
    let limits = Marks {
        vlines: motions.vlines.clone(),
        ..limits
    };
    let views_marks = Marks {
        equal_scale: true,
        ..Marks::default()
    };
    let mut out = String::new();
    let mut marks = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let areas = root.split_evenly((3, 2));
        marks += &panel(
            &areas[0],
            "joint positions (limits dashed)",
            ("t [s]", "q [rad | mm]"),
            &positions,
            &limits,
        )?;
        marks += &panel(
            &areas[1],
            "joint speeds q̇",
            ("t [s]", "q̇ [rad/s | mm/s]"),
            &speeds,
            &motions,
        )?;
        marks += &panel(
            &areas[2],
            "TCP speed",
            ("t [s]", "|v| [mm/s]"),
            &tcp,
            &motions,
        )?;
        let [xy, xz, yz] = &views;
        marks += &panel(
            &areas[3],
            "path from above",
            ("x [mm]", "y [mm]"),
            xy,
            &views_marks,
        )?;
        marks += &panel(
            &areas[4],
            "path from the front",
            ("x [mm]", "z [mm]"),
            xz,
            &views_marks,
        )?;
        marks += &panel(
            &areas[5],
            "path from the side",
            ("y [mm]", "z [mm]"),
            yz,
            &views_marks,
        )?;
        root.present().map_err(draw_err)?;
    }
    // the marks on top of the charts
    match out.rfind("</svg>") {
        Some(end) => out.insert_str(end, &marks),
        None => {
            return Err(PlotError::Draw {
                reason: "the SVG backend wrote no closing tag".into(),
            })
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t: Real, x: Real) -> TraceRow {
        TraceRow {
            t,
            robot: 1,
            line: 3,
            segment: 1,
            q: vec![x / 100.0, 0.5],
            qd: vec![1.0, 0.0],
            pose: [x, 2.0 * x, 300.0, 0.0, 0.0, 0.0],
            opening: 80.0,
        }
    }

    /// Two motions (lines 3 and 7), joint 1 limited to [-1, 2], joint 2
    /// continuous.
    fn two_motions() -> Vec<TraceRow> {
        (0..50)
            .map(|k| {
                let mut r = row(0.02 * k as Real, k as Real);
                if k >= 20 {
                    r.segment = 2;
                    r.line = 7;
                }
                r
            })
            .collect()
    }

    fn options() -> PlotOptions {
        PlotOptions {
            limits: vec![vec![(-1.0, 2.0), (Real::NEG_INFINITY, Real::INFINITY)]],
        }
    }

    /// The SVG elements `<NAME ... class="CLASS" ...>` of `text`.
    fn elements<'t>(text: &'t str, name: &str, class: &str) -> Vec<&'t str> {
        text.split('<')
            .filter(|e| {
                e.starts_with(&format!("{name} ")) && e.contains(&format!("class=\"{class}\""))
            })
            .collect()
    }

    /// A number attribute of an element.
    fn attr(element: &str, name: &str) -> Real {
        let from = element.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        let len = element[from..].find('"').unwrap();
        element[from..from + len].parse().unwrap()
    }

    #[test]
    fn the_charts_are_one_svg_with_six_panels() {
        let rows = two_motions();
        let text = svg(&rows, &options()).unwrap();
        assert!(text.starts_with("<svg"), "{}", &text[..40]);
        assert!(text.trim_end().ends_with("</svg>"));
        for title in [
            "joint positions",
            "joint speeds q̇",
            "q̇ [rad/s | mm/s]",
            "q̇1",
            "TCP speed",
            "path from above",
        ] {
            assert!(text.contains(title), "{title}");
        }
        // one polyline per joint (twice) plus the speed and three views
        assert!(text.matches("<polyline").count() >= 2 * 2 + 1 + 3);
        assert!(matches!(svg(&[], &options()), Err(PlotError::Empty)));
    }

    #[test]
    fn the_limits_are_dashed_lines_the_motions_marked_with_their_line() {
        let text = svg(&two_motions(), &options()).unwrap();
        // joint 1's two finite limits, none for the continuous joint 2
        let limits = elements(&text, "line", "limit");
        assert_eq!(limits.len(), 2, "{limits:?}");
        for l in &limits {
            assert!(l.contains("stroke-dasharray"), "{l}");
            assert_eq!(attr(l, "y1"), attr(l, "y2"), "horizontal: {l}");
        }
        // the upper limit is drawn above the lower (SVG y grows down)
        let ys: Vec<Real> = limits.iter().map(|l| attr(l, "y1")).collect();
        assert!(ys[1] < ys[0], "{ys:?}");
        assert!(text.contains("<title>q1 min -1</title>"));
        assert!(text.contains("<title>q1 max 2</title>"));
        // two motion starts, each in the three charts against time
        let lines = elements(&text, "line", "motion-start");
        assert_eq!(lines.len(), 2 * 3);
        for l in &lines {
            assert_eq!(attr(l, "x1"), attr(l, "x2"), "vertical: {l}");
        }
        let labels: Vec<&str> = elements(&text, "text", "motion-start")
            .iter()
            .map(|t| t.split_once('>').unwrap().1)
            .collect();
        assert_eq!(labels, ["l.3", "l.7", "l.3", "l.7", "l.3", "l.7"]);
        // the second motion starts later: to the right of the first
        assert!(attr(lines[1], "x1") > attr(lines[0], "x1"));
    }

    /// The path from above (panel 4: second column, second row of the
    /// 1200 × 1200 picture) is drawn at equal scale: the rows' path y = 2x
    /// climbs two pixels per pixel across.
    #[test]
    fn the_path_views_are_drawn_at_equal_scale() {
        let text = svg(&two_motions(), &options()).unwrap();
        let in_panel =
            |p: &(Real, Real)| (600.0..1200.0).contains(&p.0) && (400.0..800.0).contains(&p.1);
        let path: Vec<(Real, Real)> = text
            .split("<polyline")
            .skip(1)
            .filter_map(|e| {
                let from = e.find("points=\"")? + 8;
                let len = e[from..].find('"')?;
                let points: Vec<(Real, Real)> = e[from..from + len]
                    .split_whitespace()
                    .filter_map(|p| {
                        let (x, y) = p.split_once(',')?;
                        Some((x.parse().ok()?, y.parse().ok()?))
                    })
                    .collect();
                (points.len() >= 50 && points.iter().all(in_panel)).then_some(points)
            })
            .next()
            .expect("the path from above");
        let (first, last) = (path[0], path[path.len() - 1]);
        let slope = (last.1 - first.1) / (last.0 - first.0);
        assert!((slope + 2.0).abs() < 0.05, "{slope} px/px, not −2");
    }

    #[test]
    fn equal_scale_gives_both_axes_the_same_units_per_pixel() {
        // 100 mm across 400 px, 10 mm up 200 px: the y range widens
        let (xs, ys) = equal_scale(0.0..100.0, 5.0..15.0, (400, 200));
        assert_eq!(xs, 0.0..100.0);
        assert!(((ys.end - ys.start) / 200.0 - 100.0 / 400.0).abs() < 1e-12);
        assert!(
            (0.5 * (ys.start + ys.end) - 10.0).abs() < 1e-12,
            "about its middle"
        );
        // and the other way
        let (xs, ys) = equal_scale(0.0..1.0, 0.0..100.0, (400, 200));
        assert!(((xs.end - xs.start) / 400.0 - (ys.end - ys.start) / 200.0).abs() < 1e-12);
    }
}
