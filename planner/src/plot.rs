//! `--plot`: the path (top view, x–y, equal scales) and the speed profile
//! against time, drawn with plotters (the SVG backend lm's `--plot` uses):
//! labelled ticks and a grid on both charts, so values read off the chart.

use crate::Plan;
use plotters::prelude::*;

/// Why the charts could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("drawing the charts: {reason}")]
    Draw { reason: String },
}

fn draw_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw {
        reason: format!("{e:?}"),
    }
}

/// Size of one chart [px]; the two stand side by side.
const CHART: (u32, u32) = (480, 400);

fn bounds(pts: &[(f64, f64)]) -> (f64, f64, f64, f64) {
    pts.iter().fold(
        (f64::MAX, f64::MIN, f64::MAX, f64::MIN),
        |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
    )
}

/// A range that is never empty nor infinite.
fn span(lo: f64, hi: f64) -> std::ops::Range<f64> {
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0..1.0;
    }
    if hi - lo < 1e-9 {
        return (lo - 0.5)..(hi + 0.5);
    }
    lo..hi
}

/// The SVG text for a plan.
pub fn svg(plan: &Plan) -> Result<String, PlotError> {
    let s = &plan.sampled.samples;
    let path: Vec<(f64, f64)> = s
        .iter()
        .map(|p| (p.pose.translation.vector.x, p.pose.translation.vector.y))
        .collect();
    let speed: Vec<(f64, f64)> = s.iter().map(|p| (p.t, p.linear_velocity.norm())).collect();
    let (xmin, xmax, ymin, ymax) = bounds(&path);
    // Equal scales on both axes for the top view, with a margin.
    let side = (xmax - xmin).max(ymax - ymin).max(1e-9) * 1.1;
    let (cx, cy) = (0.5 * (xmin + xmax), 0.5 * (ymin + ymax));
    let (_, tmax, _, vmax) = bounds(&speed);
    let lim = plan.spec.limits.speed;
    let top = vmax.max(if lim.is_finite() {
        lim.min(vmax * 1.5)
    } else {
        vmax
    }) * 1.05;
    // V (wanted) at each sample, where the path has a linear speed.
    let wanted: Vec<(f64, f64)> = s
        .iter()
        .filter(|p| !plan.path.pieces[p.piece].rotation)
        .map(|p| {
            let (piece, u) = (p.piece, p.u);
            let v = plan
                .path
                .knots
                .iter()
                .find(|k| k.piece == piece && k.u >= u)
                .map_or(0.0, |k| k.v_wanted);
            (p.t, v.min(top))
        })
        .collect();
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (2 * CHART.0, CHART.1)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (left, right) = root.split_horizontally(CHART.0);

        let mut top_view = ChartBuilder::on(&left)
            .caption(
                format!("{}: path (top view)", plan.spec.name),
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(
                span(cx - side / 2.0, cx + side / 2.0),
                span(cy - side / 2.0, cy + side / 2.0),
            )
            .map_err(draw_err)?;
        top_view
            .configure_mesh()
            .x_desc("x [mm]")
            .y_desc("y [mm]")
            .draw()
            .map_err(draw_err)?;
        top_view
            .draw_series(LineSeries::new(
                path.iter().copied(),
                RGBColor(0x1f, 0x77, 0xb4).stroke_width(2),
            ))
            .map_err(draw_err)?;

        let mut profile = ChartBuilder::on(&right)
            .caption("speed |v| against time", ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(span(0.0, tmax.max(1e-9)), span(0.0, top.max(1e-9)))
            .map_err(draw_err)?;
        profile
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc("|v| [mm/s]")
            .draw()
            .map_err(draw_err)?;
        let grey = RGBColor(0x99, 0x99, 0x99);
        profile
            .draw_series(DashedLineSeries::new(
                wanted.iter().copied(),
                4,
                3,
                grey.into(),
            ))
            .map_err(draw_err)?
            .label("V wanted")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], grey));
        if lim.is_finite() && lim <= top {
            let red = RGBColor(0xd6, 0x27, 0x28);
            profile
                .draw_series(DashedLineSeries::new(
                    [(0.0, lim), (tmax.max(1e-9), lim)],
                    2,
                    2,
                    red.into(),
                ))
                .map_err(draw_err)?
                .label("speed limit")
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], red));
        }
        let green = RGBColor(0x2c, 0xa0, 0x2c);
        profile
            .draw_series(LineSeries::new(
                speed.iter().copied(),
                green.stroke_width(2),
            ))
            .map_err(draw_err)?
            .label("|v|")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], green));
        profile
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(out)
}
