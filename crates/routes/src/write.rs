//! Writing route files in the Leaderboard 2.0 XML layout (what the parser reads back).

use crate::model::{ParamValue, RouteFile};
use std::fmt::Write;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Shortest decimal that reads back as the same f64 (so a written file parses to equal values).
fn num(v: f64) -> String {
    format!("{v}")
}

/// The route file as Leaderboard 2.0 XML text.
pub fn write_route_file(file: &RouteFile) -> String {
    let mut out = String::from("<?xml version='1.0' encoding='utf-8'?>\n<routes>\n");
    for r in &file.routes {
        let _ = writeln!(
            out,
            "   <route id=\"{}\" town=\"{}\">",
            esc(&r.id),
            esc(&r.town)
        );
        if !r.weathers.is_empty() {
            out.push_str("      <weathers>\n");
            for w in &r.weathers {
                let mut attrs = format!("route_percentage=\"{}\"", num(w.route_percentage));
                let mut copy = w.clone();
                for name in crate::model::WeatherKeyframe::FIELDS {
                    if let Some(Some(v)) = copy.slot(name).map(|s| *s) {
                        let _ = write!(attrs, " {name}=\"{}\"", num(v));
                    }
                }
                let _ = writeln!(out, "         <weather {attrs}/>");
            }
            out.push_str("      </weathers>\n");
        }
        out.push_str("      <waypoints>\n");
        for p in &r.keypoints {
            let _ = writeln!(
                out,
                "         <position x=\"{}\" y=\"{}\" z=\"{}\"/>",
                num(p.x),
                num(p.y),
                num(p.z)
            );
        }
        out.push_str("      </waypoints>\n");
        if r.scenarios.is_empty() {
            out.push_str("      <scenarios>\n      </scenarios>\n");
        } else {
            out.push_str("      <scenarios>\n");
            for s in &r.scenarios {
                let _ = writeln!(
                    out,
                    "         <scenario name=\"{}\" type=\"{}\">",
                    esc(&s.name),
                    esc(&s.scenario_type)
                );
                let t = &s.trigger;
                let _ = writeln!(
                    out,
                    "            <trigger_point x=\"{}\" y=\"{}\" z=\"{}\" yaw=\"{}\"/>",
                    num(t.location.x),
                    num(t.location.y),
                    num(t.location.z),
                    num(t.yaw_deg)
                );
                for p in &s.params {
                    let attrs: Vec<String> = if p.attributes.is_empty() {
                        match &p.value {
                            ParamValue::Integer(i) => vec![format!("value=\"{i}\"")],
                            ParamValue::Number(x) => vec![format!("value=\"{}\"", num(*x))],
                            ParamValue::Bool(b) => vec![format!("value=\"{b}\"")],
                            ParamValue::Text(t) => vec![format!("value=\"{}\"", esc(t))],
                            ParamValue::Location { location, yaw_deg } => {
                                let mut v = vec![
                                    format!("x=\"{}\"", num(location.x)),
                                    format!("y=\"{}\"", num(location.y)),
                                    format!("z=\"{}\"", num(location.z)),
                                ];
                                if let Some(y) = yaw_deg {
                                    v.push(format!("yaw=\"{}\"", num(*y)));
                                }
                                v
                            }
                            ParamValue::Interval { from, to } => {
                                vec![
                                    format!("from=\"{}\"", num(*from)),
                                    format!("to=\"{}\"", num(*to)),
                                ]
                            }
                            ParamValue::Other => vec![],
                        }
                    } else {
                        p.attributes
                            .iter()
                            .map(|(k, v)| format!("{k}=\"{}\"", esc(v)))
                            .collect()
                    };
                    let _ = writeln!(out, "            <{} {}/>", p.name, attrs.join(" "));
                }
                out.push_str("         </scenario>\n");
            }
            out.push_str("      </scenarios>\n");
        }
        out.push_str("   </route>\n");
    }
    out.push_str("</routes>\n");
    out
}
