//! `lm run --plot FILE.svg` (cli.md): the run's trace drawn as charts —
//! joint positions and speeds against time, the speed of ROBOT(i)'s origin
//! (the TCP), and the path seen from above (x, y), from the front (x, z)
//! and from the side (y, z). Built from the trace rows, one colour per
//! joint or robot.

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

/// One chart: `series` of (label, points) in a panel.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    series: &Series,
) -> Result<(), PlotError> {
    let xs = range(series.iter().flat_map(|s| s.1.iter().map(|p| p.0)));
    let ys = range(series.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(xs, ys)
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
    Ok(())
}

/// The charts of `rows` as an SVG document.
pub fn svg(rows: &[TraceRow]) -> Result<String, PlotError> {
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
    for robot in 1..=robots {
        for j in 0..joints {
            let pick = |f: fn(&TraceRow) -> &Vec<Real>| -> Vec<(Real, Real)> {
                of(robot)
                    .filter_map(|r| f(r).get(j).map(|v| (r.t, *v)))
                    .collect()
            };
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
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let areas = root.split_evenly((3, 2));
        panel(
            &areas[0],
            "joint positions",
            ("t [s]", "q [rad | mm]"),
            &positions,
        )?;
        panel(
            &areas[1],
            "joint speeds",
            ("t [s]", "q̇ [rad/s | mm/s]"),
            &speeds,
        )?;
        panel(&areas[2], "TCP speed", ("t [s]", "|v| [mm/s]"), &tcp)?;
        let [xy, xz, yz] = &views;
        panel(&areas[3], "path from above", ("x [mm]", "y [mm]"), xy)?;
        panel(&areas[4], "path from the front", ("x [mm]", "z [mm]"), xz)?;
        panel(&areas[5], "path from the side", ("y [mm]", "z [mm]"), yz)?;
        root.present().map_err(draw_err)?;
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

    #[test]
    fn the_charts_are_one_svg_with_six_panels() {
        let rows: Vec<TraceRow> = (0..50).map(|k| row(0.02 * k as Real, k as Real)).collect();
        let text = svg(&rows).unwrap();
        assert!(text.starts_with("<svg"), "{}", &text[..40]);
        for title in [
            "joint positions",
            "joint speeds",
            "TCP speed",
            "path from above",
        ] {
            assert!(text.contains(title), "{title}");
        }
        // one polyline per joint (twice) plus the speed and three views
        assert!(text.matches("<polyline").count() >= 2 * 2 + 1 + 3);
        assert!(matches!(svg(&[]), Err(PlotError::Empty)));
    }
}
