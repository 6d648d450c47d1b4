//! The replay page: one HTML file holding the scene (JSON), the viewer's
//! script and three.js (its minified ES module build, vendored in
//! runtime/assets/replay/ from the npm package, imported from a blob URL),
//! so that it opens with no network and no other file.

use super::scene::Scene;

/// three.js, as `runtime/assets/replay/refresh.sh` vendors it.
pub const THREE_JS: &str = include_str!("../../assets/replay/three.module.min.js");
/// three.js's licence (MIT), carried into every page with the code.
pub const THREE_LICENSE: &str = include_str!("../../assets/replay/THREE-LICENSE");
const VIEWER_JS: &str = include_str!("../../assets/replay/viewer.js");

const STYLE: &str = "html,body{margin:0;height:100%;font:14px/1.4 system-ui,sans-serif;color:#222}\
body{display:flex;flex-direction:column}#view{flex:1;min-height:200px;position:relative;overflow:hidden}\
#bar{display:flex;gap:.8em;align-items:center;padding:.4em .8em;background:#eceef1;border-top:1px solid #ccc}\
#track{flex:1;position:relative}#time{width:100%}#marks{position:absolute;left:0;right:0;top:-4px;height:6px;pointer-events:none}\
.mark{position:absolute;width:3px;height:8px;background:#d0021b;margin-left:-1px}#shown{font-variant-numeric:tabular-nums;min-width:12em}\
#status{position:absolute;top:.5em;left:.8em;color:#b00020}#info{padding:0 .8em;max-height:6em;overflow:auto}#info ul{margin:.2em 0}";

/// The page of `scene`, titled `title` (the program's name).
pub fn html(scene: &Scene, title: &str) -> String {
    let title = escape(title);
    let json = scene.to_json().replace("</", "<\\/");
    let licence = THREE_LICENSE.replace("*/", "* /");
    let mut h = String::with_capacity(THREE_JS.len() + json.len() + 8192);
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">");
    h.push_str(&format!(
        "<title>lm replay: {title}</title><style>{STYLE}</style></head><body>\n"
    ));
    h.push_str("<div id=\"view\"><div id=\"status\">loading the replay…</div></div>\n");
    h.push_str("<div id=\"bar\"><button id=\"play\" type=\"button\">play</button>\
<label>speed <select id=\"speed\"><option value=\"0.25\">0.25×</option><option value=\"0.5\">0.5×</option>\
<option value=\"1\" selected>1×</option><option value=\"2\">2×</option><option value=\"4\">4×</option></select></label>\
<div id=\"track\"><div id=\"marks\"></div><input id=\"time\" type=\"range\" min=\"0\" max=\"0\" step=\"0.001\" value=\"0\" aria-label=\"time\"></div>\
<span id=\"shown\">0 s</span></div>\n");
    h.push_str(&format!(
        "<div id=\"info\"><b>{title}</b> — drag to turn, wheel to zoom<ul id=\"collisions\"></ul></div>\n"
    ));
    h.push_str("<script type=\"application/json\" id=\"scene\">");
    h.push_str(&json);
    h.push_str("</script>\n<script type=\"text/plain\" id=\"three\">/*\nthree.js, MIT licence:\n");
    h.push_str(&licence);
    h.push_str("*/\n");
    h.push_str(THREE_JS);
    h.push_str("</script>\n<script type=\"module\">\n");
    h.push_str(VIEWER_JS);
    h.push_str("</script>\n</body></html>\n");
    h
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inlined_scripts_cannot_end_their_element() {
        for (name, text) in [("three.js", THREE_JS), ("viewer", VIEWER_JS)] {
            let lower = text.to_ascii_lowercase();
            assert!(!lower.contains("</script"), "{name}");
            assert!(!lower.contains("<!--"), "{name}");
        }
    }
}
