//! `--plot`: the path (top view, x–y) and the speed profile against time, as
//! a self-contained SVG written by hand (no plotting dependency needed for
//! two polylines and their axes).

use crate::Plan;
use std::fmt::Write;

const W: f64 = 480.0;
const H: f64 = 360.0;
const M: f64 = 40.0;

struct Frame {
    x0: f64,
    y0: f64,
    xmin: f64,
    xmax: f64,
    ymin: f64,
    ymax: f64,
}

impl Frame {
    fn map(&self, x: f64, y: f64) -> (f64, f64) {
        let sx = (W - 2.0 * M) / (self.xmax - self.xmin).max(1e-12);
        let sy = (H - 2.0 * M) / (self.ymax - self.ymin).max(1e-12);
        (
            self.x0 + M + (x - self.xmin) * sx,
            self.y0 + H - M - (y - self.ymin) * sy,
        )
    }

    fn polyline(&self, out: &mut String, pts: &[(f64, f64)], style: &str) {
        let _ = write!(out, "<polyline fill=\"none\" {style} points=\"");
        for &(x, y) in pts {
            let (px, py) = self.map(x, y);
            let _ = write!(out, "{px:.2},{py:.2} ");
        }
        out.push_str("\"/>\n");
    }

    fn axes(&self, out: &mut String, title: &str, xl: &str, yl: &str) {
        let _ = writeln!(
            out,
            "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"#888\"/>",
            self.x0 + M,
            self.y0 + M,
            W - 2.0 * M,
            H - 2.0 * M
        );
        let _ = writeln!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"13\" text-anchor=\"middle\">{title}</text>",
            self.x0 + W / 2.0,
            self.y0 + M - 12.0
        );
        let _ = writeln!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"middle\">{xl}: {:.4} … {:.4}</text>",
            self.x0 + W / 2.0,
            self.y0 + H - M + 16.0,
            self.xmin,
            self.xmax
        );
        let _ = writeln!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\">{yl}: {:.4} … {:.4}</text>",
            self.x0 + M,
            self.y0 + H - 6.0,
            self.ymin,
            self.ymax
        );
    }
}

fn bounds(pts: &[(f64, f64)]) -> (f64, f64, f64, f64) {
    pts.iter().fold(
        (f64::MAX, f64::MIN, f64::MAX, f64::MIN),
        |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
    )
}

/// The SVG text for a plan.
pub fn svg(plan: &Plan) -> String {
    let s = &plan.sampled.samples;
    let path: Vec<(f64, f64)> = s
        .iter()
        .map(|p| (p.pose.translation.vector.x, p.pose.translation.vector.y))
        .collect();
    let speed: Vec<(f64, f64)> = s.iter().map(|p| (p.t, p.linear_velocity.norm())).collect();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\">",
        2.0 * W,
        H
    );
    let (xmin, xmax, ymin, ymax) = bounds(&path);
    // Equal scales on both axes for the top view.
    let span = (xmax - xmin).max(ymax - ymin).max(1e-9);
    let (cx, cy) = (0.5 * (xmin + xmax), 0.5 * (ymin + ymax));
    let f = Frame {
        x0: 0.0,
        y0: 0.0,
        xmin: cx - span / 2.0,
        xmax: cx + span / 2.0,
        ymin: cy - span / 2.0,
        ymax: cy + span / 2.0,
    };
    f.axes(
        &mut out,
        &format!("{}: path (top view)", plan.spec.name),
        "x [mm]",
        "y [mm]",
    );
    f.polyline(&mut out, &path, "stroke=\"#1f77b4\" stroke-width=\"1.5\"");
    let (_, tmax, _, vmax) = bounds(&speed);
    let lim = plan.spec.limits.speed;
    let top = vmax.max(if lim.is_finite() {
        lim.min(vmax * 1.5)
    } else {
        vmax
    }) * 1.05;
    let g = Frame {
        x0: W,
        y0: 0.0,
        xmin: 0.0,
        xmax: tmax.max(1e-9),
        ymin: 0.0,
        ymax: top.max(1e-9),
    };
    g.axes(&mut out, "speed |v| against time", "t [s]", "|v| [mm/s]");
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
    g.polyline(
        &mut out,
        &wanted,
        "stroke=\"#999\" stroke-dasharray=\"4 3\"",
    );
    if lim.is_finite() && lim <= top {
        g.polyline(
            &mut out,
            &[(0.0, lim), (g.xmax, lim)],
            "stroke=\"#d62728\" stroke-dasharray=\"2 2\"",
        );
    }
    g.polyline(&mut out, &speed, "stroke=\"#2ca02c\" stroke-width=\"1.5\"");
    out.push_str("</svg>\n");
    out
}
