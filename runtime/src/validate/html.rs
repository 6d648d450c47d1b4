//! The HTML report (`lm validate --html`): one self-contained file (no
//! network, no other file): the summary, the table of (program, cell)
//! pairs, every run in a table sorted by a click on a column, and each
//! failing run with its message, what replays it, the events before the
//! failure, its plots (SVG, inline) when the caller made them, and the end
//! of what it printed.

use super::junit::escape;
use super::report::BatchReport;
use super::RunResult;
use std::collections::BTreeMap;
use std::fmt::Write;

const STYLE: &str = "body{font:14px/1.4 system-ui,sans-serif;margin:2em;color:#222}\
table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #ccc;padding:.25em .6em;text-align:left}\
th{background:#f2f2f2;cursor:pointer;user-select:none}td.n{text-align:right;font-variant-numeric:tabular-nums}\
tr.fail td{background:#fde8e8}.ok{color:#176f2c}.bad{color:#b00020;font-weight:600}\
pre{background:#f7f7f7;padding:.6em;overflow:auto}section.run{border-left:4px solid #b00020;padding-left:1em;margin:1.5em 0}";

// Sorts a table by the clicked column: numbers as numbers (the cell's
// data-v when there is one), else as text; a second click reverses. A
// hash `#sort=TABLE:COLUMN` sorts on opening (a link, or a browser test);
// the body is marked ready once the script ran.
const SCRIPT: &str = "document.querySelectorAll('table.sortable th').forEach(function(th){\
th.addEventListener('click',function(){var i=th.cellIndex,t=th.closest('table'),b=t.tBodies[0],\
rows=Array.prototype.slice.call(b.rows),dir=th.dataset.dir==='asc'?-1:1;th.dataset.dir=dir===1?'asc':'desc';\
function v(r){var c=r.cells[i],d=c.dataset.v!==undefined?c.dataset.v:c.textContent,n=parseFloat(d);return isNaN(n)?d:n;}\
rows.sort(function(a,c){var x=v(a),y=v(c);return (x<y?-1:x>y?1:0)*dir;});rows.forEach(function(r){b.appendChild(r);});});});\
var h=location.hash.match(/^#sort=(\\w+):(\\d+)$/);if(h){var t=document.getElementById(h[1]);if(t)t.tHead.rows[0].cells[+h[2]].click();}\
document.body.dataset.ready='1';";

/// What the caller made for failing runs, by their index in `report.runs`.
#[derive(Clone, Debug, Default)]
pub struct Accounts {
    /// an SVG document of the run's plots
    pub plots: BTreeMap<usize, String>,
    /// the address of the run's 3D replay (`lm run --replay`), relative to
    /// the report
    pub replays: BTreeMap<usize, String>,
}

/// The report as one HTML page, with what `accounts` holds for its failing
/// runs.
pub fn html(report: &BatchReport, accounts: &Accounts) -> String {
    let plots = &accounts.plots;
    let s = &report.summary;
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>lm validate: {} of {} runs passed</title><style>{STYLE}</style></head><body>\n",
        s.passed, s.runs
    );
    let _ = writeln!(
        h,
        "<h1>lm validate</h1>\n<p class=\"{}\" id=\"summary\">{} runs: {} passed, {} failed</p>",
        if s.failed == 0 { "ok" } else { "bad" },
        s.runs,
        s.passed,
        s.failed
    );
    let kinds: Vec<String> = s
        .by_kind
        .iter()
        .filter(|(_, &n)| n > 0)
        .map(|(k, n)| format!("{k}: {n}"))
        .collect();
    if !kinds.is_empty() {
        let _ = writeln!(h, "<p>Failures by kind: {}</p>", escape(&kinds.join(", ")));
    }
    if let Some(sh) = report.batch.shard {
        let _ = writeln!(h, "<p>Shard {sh} of the batch.</p>");
    }
    // the pairs
    h.push_str("<h2>Programs and cells</h2>\n<table class=\"sortable\" id=\"groups\"><thead><tr><th>program</th><th>cell</th><th>passed</th><th>failed</th><th>worst clearance [mm]</th><th>cycle min [s]</th><th>median</th><th>max</th><th>speed ratio</th><th>acc. ratio</th><th>torque ratio</th><th>first failure</th></tr></thead><tbody>\n");
    for g in &report.groups {
        let cycle = |f: fn(&super::summary::Spread) -> f64| g.cycle_s.as_ref().map(f);
        let _ = writeln!(
            h,
            "<tr{}><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>{}{}{}{}{}{}{}<td>{}</td></tr>",
            if g.failed > 0 { " class=\"fail\"" } else { "" },
            escape(&g.file),
            escape(&g.cell),
            g.passed,
            g.failed,
            num(g.worst_clearance_mm, 3),
            num(cycle(|s| s.min), 3),
            num(cycle(|s| s.median), 3),
            num(cycle(|s| s.max), 3),
            num(Some(g.max_joint_speed_ratio), 3),
            num(Some(g.max_joint_acc_ratio), 3),
            num(g.max_joint_torque_ratio, 3),
            g.first_failure
                .as_ref()
                .map(|f| format!("seed {}: {}", f.seed, escape(&f.reason)))
                .unwrap_or_default()
        );
    }
    h.push_str("</tbody></table>\n");
    // every run
    h.push_str("<h2>Runs</h2>\n<table class=\"sortable\" id=\"runs\"><thead><tr><th>program</th><th>cell</th><th>seed</th><th>status</th><th>kind</th><th>duration [s]</th><th>clearance [mm]</th><th>speed ratio</th><th>acc. ratio</th><th>message</th></tr></thead><tbody>\n");
    for (i, r) in report.runs.iter().enumerate() {
        let o = &r.outcome;
        let f = o.failure.as_ref();
        let _ = writeln!(
            h,
            "<tr{}><td>{}</td><td>{}</td><td class=\"n\">{}</td><td>{}</td><td>{}</td>{}{}{}{}<td>{}</td></tr>",
            if f.is_some() { " class=\"fail\"" } else { "" },
            escape(&r.file),
            escape(&r.cell),
            r.seed,
            match f {
                Some(_) => format!("<a href=\"#run-{i}\" class=\"bad\">fail</a>"),
                None => "<span class=\"ok\">pass</span>".to_string(),
            },
            f.map(|f| f.kind.name()).unwrap_or(""),
            num(Some(o.duration_s), 3),
            num(o.clearance_mm, 3),
            num(Some(o.max_joint_speed_ratio), 3),
            num(Some(o.max_joint_acc_ratio), 3),
            f.map(|f| escape(&f.message)).unwrap_or_default()
        );
    }
    h.push_str("</tbody></table>\n");
    // the failing runs
    let failing: Vec<(usize, &RunResult)> = report
        .runs
        .iter()
        .enumerate()
        .filter(|(_, r)| !r.outcome.passed())
        .collect();
    if !failing.is_empty() {
        h.push_str("<h2>Failing runs</h2>\n");
    }
    for (i, r) in failing {
        let Some(f) = &r.outcome.failure else {
            continue;
        };
        let _ = writeln!(
            h,
            "<section class=\"run\" id=\"run-{i}\"><h3>{} in {}, seed {}</h3><p class=\"bad\">{}</p><p>Replay: <code>lm run {} --cell {} --seed {} --trace trace.csv --plot plot.svg</code></p>",
            escape(&r.file),
            escape(&r.cell),
            r.seed,
            escape(&f.to_string()),
            escape(&r.file),
            escape(&r.cell),
            r.seed
        );
        if !r.outcome.events.is_empty() {
            h.push_str("<p>Before the failure:</p><table class=\"events\"><thead><tr><th>t [s]</th><th>line</th><th>event</th></tr></thead><tbody>\n");
            for e in &r.outcome.events {
                let _ = writeln!(
                    h,
                    "<tr><td class=\"n\">{:.4}</td><td class=\"n\">{}</td><td>{}</td></tr>",
                    e.t,
                    e.line,
                    escape(&e.what)
                );
            }
            h.push_str("</tbody></table>\n");
        }
        if let Some(href) = accounts.replays.get(&i) {
            let _ = writeln!(
                h,
                "<p><a href=\"{}\">The run in 3D</a> (its replay: play, pause, speed, time slider).</p>",
                escape(href)
            );
        }
        if let Some(svg) = plots.get(&i) {
            // the SVG document inline, less its XML declaration
            let body = svg.find("<svg").map_or(svg.as_str(), |k| &svg[k..]);
            let _ = writeln!(h, "<div class=\"plot\">{body}</div>");
        }
        if let Some(out) = r.outcome.output.as_deref().filter(|o| !o.is_empty()) {
            let _ = writeln!(
                h,
                "<p>The end of what it printed:</p><pre>{}</pre>",
                escape(out)
            );
        }
        h.push_str("</section>\n");
    }
    let _ = write!(h, "<script>{SCRIPT}</script>\n</body></html>\n");
    h
}

/// A numeric cell: its value with `digits` decimals, sortable (data-v);
/// empty when there is none.
fn num(v: Option<f64>, digits: usize) -> String {
    match v.filter(|x| x.is_finite()) {
        Some(x) => format!("<td class=\"n\" data-v=\"{x}\">{x:.digits$}</td>"),
        None => "<td class=\"n\" data-v=\"-1e308\"></td>".to_string(),
    }
}
