//! Streams the network into OpenDRIVE 1.4 text laid out like CARLA's RoadRunner towns
//! (header + geoReference, roads, controllers, junctions). Numbers are written with fixed
//! precision and trailing zeros dropped, so the text is deterministic and compact.

use crate::model::*;
use std::fmt::Write;

/// Decimal places: positions/lengths/widths to the micrometre, angles to the nanoradian.
const P_LEN: usize = 6;
const P_ANG: usize = 9;
const P_CURV: usize = 12;

fn num(out: &mut String, x: f64, prec: usize) {
    let start = out.len();
    let _ = write!(out, "{:.*}", prec, x);
    if out[start..].contains('.') {
        let trimmed = out[start..]
            .trim_end_matches('0')
            .trim_end_matches('.')
            .len();
        out.truncate(start + trimmed);
    }
    if &out[start..] == "-0" {
        out.truncate(start);
        out.push('0');
    }
}

struct W {
    out: String,
}

impl W {
    fn raw(&mut self, s: &str) {
        self.out.push_str(s);
    }
    /// ` name="value"` for a length-like number.
    fn f(&mut self, name: &str, x: f64) {
        self.fp(name, x, P_LEN);
    }
    fn fp(&mut self, name: &str, x: f64, prec: usize) {
        self.out.push(' ');
        self.out.push_str(name);
        self.out.push_str("=\"");
        num(&mut self.out, x, prec);
        self.out.push('"');
    }
    fn i(&mut self, name: &str, x: impl std::fmt::Display) {
        let _ = write!(self.out, " {name}=\"{x}\"");
    }
    fn s(&mut self, name: &str, x: &str) {
        let _ = write!(self.out, " {name}=\"{x}\"");
    }
    /// `<tag s="0" a=".." b=".." c="0" d="0"/>`: OpenDRIVE's cubic records, here at most linear.
    fn poly(&mut self, indent: &str, tag: &str, s_name: &str, a: f64, b: f64) {
        self.raw(indent);
        self.raw("<");
        self.raw(tag);
        self.f(s_name, 0.0);
        self.f("a", a);
        self.fp("b", b, P_CURV);
        self.raw(" c=\"0\" d=\"0\"/>\n");
    }
}

fn link(w: &mut W, tag: &str, l: &LinkTo) {
    w.raw("      <");
    w.raw(tag);
    match *l {
        LinkTo::Road { id, contact } => {
            w.s("elementType", "road");
            w.i("elementId", id);
            w.s("contactPoint", contact.as_str());
        }
        LinkTo::Junction(id) => {
            w.s("elementType", "junction");
            w.i("elementId", id);
        }
    }
    w.raw("/>\n");
}

fn mark(w: &mut W, m: &Mark) {
    w.raw("            <roadMark sOffset=\"0\"");
    w.s("type", m.kind);
    w.s("material", "standard");
    w.s("color", m.color);
    if m.width > 0.0 {
        w.f("width", m.width);
    }
    w.s("laneChange", m.lane_change);
    w.raw("/>\n");
}

fn lane(w: &mut W, l: &Lane) {
    w.raw("          <lane");
    w.i("id", l.id);
    w.s("type", l.ty.as_str());
    w.raw(" level=\"false\">\n");
    if l.pred.is_some() || l.succ.is_some() {
        w.raw("            <link>\n");
        if let Some(p) = l.pred {
            let _ = writeln!(w.out, "              <predecessor id=\"{p}\"/>");
        }
        if let Some(s) = l.succ {
            let _ = writeln!(w.out, "              <successor id=\"{s}\"/>");
        }
        w.raw("            </link>\n");
    }
    w.poly("            ", "width", "sOffset", l.width_a, l.width_b);
    mark(w, &l.mark);
    w.raw("          </lane>\n");
}

fn validity(w: &mut W, (from, to): (i32, i32)) {
    let _ = writeln!(
        w.out,
        "        <validity fromLane=\"{from}\" toLane=\"{to}\"/>"
    );
}

fn road(w: &mut W, r: &Road) {
    let len = r.length();
    w.raw("  <road");
    w.s("name", &r.name);
    w.f("length", len);
    w.i("id", r.id);
    w.i("junction", r.junction);
    w.raw(">\n");
    if r.pred.is_some() || r.succ.is_some() {
        w.raw("    <link>\n");
        if let Some(p) = &r.pred {
            link(w, "predecessor", p);
        }
        if let Some(s) = &r.succ {
            link(w, "successor", s);
        }
        w.raw("    </link>\n");
    }
    let _ = writeln!(
        w.out,
        "    <type s=\"0\" type=\"town\">\n      <speed max=\"{}\" unit=\"km/h\"/>\n    </type>",
        r.speed_kmh
    );
    w.raw("    <planView>\n");
    let mut pose = r.start;
    let mut s = 0.0;
    for g in &r.prims {
        w.raw("      <geometry");
        w.f("s", s);
        w.f("x", pose.x);
        w.f("y", pose.y);
        w.fp("hdg", pose.hdg, P_ANG);
        w.f("length", g.length());
        w.raw(">\n");
        match g {
            crate::geom::Prim::Line { .. } => w.raw("        <line/>\n"),
            crate::geom::Prim::Arc { curvature, .. } => {
                w.raw("        <arc");
                w.fp("curvature", *curvature, P_CURV);
                w.raw("/>\n");
            }
        }
        w.raw("      </geometry>\n");
        s += g.length();
        pose = g.advance(pose);
    }
    w.raw("    </planView>\n");
    w.raw("    <elevationProfile>\n");
    w.poly("      ", "elevation", "s", 0.0, 0.0);
    w.raw("    </elevationProfile>\n    <lateralProfile/>\n    <lanes>\n");
    w.poly("      ", "laneOffset", "s", r.lane_offset, 0.0);
    w.raw("      <laneSection s=\"0\">\n");
    if !r.left.is_empty() {
        w.raw("        <left>\n");
        for l in r.left.iter().rev() {
            lane(w, l);
        }
        w.raw("        </left>\n");
    }
    w.raw("        <center>\n          <lane id=\"0\" type=\"none\" level=\"false\">\n");
    mark(w, &r.center_mark);
    w.raw("          </lane>\n        </center>\n");
    if !r.right.is_empty() {
        w.raw("        <right>\n");
        for l in &r.right {
            lane(w, l);
        }
        w.raw("        </right>\n");
    }
    w.raw("      </laneSection>\n    </lanes>\n");
    if !r.crosswalks.is_empty() {
        w.raw("    <objects>\n");
        for c in &r.crosswalks {
            w.raw("      <object");
            w.i("id", c.id);
            w.s("name", "Crosswalk");
            w.f("s", c.s);
            w.f("t", c.t);
            w.raw(" zOffset=\"0\"");
            w.fp("hdg", c.hdg, P_ANG);
            w.raw(" roll=\"0\" pitch=\"0\" orientation=\"+\" type=\"crosswalk\"");
            w.f("width", c.width);
            w.f("length", c.length);
            w.raw(">\n        <outline>\n");
            let (hu, hv) = (0.5 * c.length, 0.5 * c.width);
            for (u, v) in [(hu, hv), (hu, -hv), (-hu, -hv), (-hu, hv), (hu, hv)] {
                w.raw("          <cornerLocal");
                w.f("u", u);
                w.f("v", v);
                w.raw(" z=\"0\"/>\n");
            }
            w.raw("        </outline>\n      </object>\n");
        }
        w.raw("    </objects>\n");
    }
    if !r.signals.is_empty() || !r.refs.is_empty() {
        w.raw("    <signals>\n");
        for g in &r.signals {
            w.raw("      <signal");
            w.s("name", &g.name);
            w.i("id", g.id);
            w.f("s", g.s);
            w.f("t", g.t);
            w.f("zOffset", g.z_offset);
            w.raw(" hOffset=\"0\" roll=\"0\" pitch=\"0\"");
            w.s("orientation", g.orientation);
            w.s("dynamic", if g.dynamic { "yes" } else { "no" });
            w.s("country", "OpenDRIVE");
            w.s("type", g.kind);
            w.s("subtype", "-1");
            w.f("value", g.value);
            if let Some(u) = g.unit {
                w.s("unit", u);
            }
            w.s("text", "");
            w.f("height", g.height);
            w.f("width", g.width);
            w.raw(">\n");
            validity(w, g.validity);
            w.raw("      </signal>\n");
        }
        for g in &r.refs {
            w.raw("      <signalReference");
            w.i("id", g.id);
            w.f("s", g.s);
            w.f("t", g.t);
            w.s("orientation", g.orientation);
            w.raw(">\n");
            validity(w, g.validity);
            w.raw("      </signalReference>\n");
        }
        w.raw("    </signals>\n");
    }
    w.raw("  </road>\n");
}

/// Bounds (north, south, east, west) of the road reference lines, padded by `pad` metres.
fn bounds(net: &Network, pad: f64) -> (f64, f64, f64, f64) {
    let (mut n, mut s, mut e, mut wst) = (f64::MIN, f64::MAX, f64::MIN, f64::MAX);
    for r in &net.roads {
        let mut p = r.start;
        for pose in std::iter::once(p).chain(r.prims.iter().map(|g| {
            p = g.advance(p);
            p
        })) {
            n = n.max(pose.y);
            s = s.min(pose.y);
            e = e.max(pose.x);
            wst = wst.min(pose.x);
        }
    }
    (n + pad, s - pad, e + pad, wst - pad)
}

pub(crate) fn write(net: &Network, name: &str, size_hint: usize) -> String {
    let mut w = W {
        out: String::with_capacity(size_hint),
    };
    let (n, s, e, west) = bounds(net, 20.0);
    w.raw("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<OpenDRIVE>\n  <header revMajor=\"1\" revMinor=\"4\"");
    w.s("name", name);
    w.raw(" version=\"1\"");
    w.f("north", n);
    w.f("south", s);
    w.f("east", e);
    w.f("west", west);
    w.raw(" vendor=\"priboot-towngen\">\n");
    // CARLA's towns use a transverse Mercator at lat/lon 0 with metre units; so do we.
    w.raw("    <geoReference><![CDATA[+proj=tmerc +lat_0=0 +lon_0=0 +k=1 +x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs]]></geoReference>\n");
    w.raw("  </header>\n");
    for r in &net.roads {
        road(&mut w, r);
    }
    for c in &net.controllers {
        let _ = writeln!(
            w.out,
            "  <controller name=\"ctrl{0}\" id=\"{0}\" sequence=\"{1}\">\n    <control signalId=\"{2}\" type=\"\"/>\n  </controller>",
            c.id, c.sequence, c.signal
        );
    }
    for j in &net.junctions {
        let _ = writeln!(w.out, "  <junction id=\"{0}\" name=\"junction{0}\">", j.id);
        for c in &j.connections {
            let _ = writeln!(
                w.out,
                "    <connection id=\"{}\" incomingRoad=\"{}\" connectingRoad=\"{}\" contactPoint=\"start\">",
                c.id, c.incoming, c.connecting
            );
            for (from, to) in &c.lane_links {
                let _ = writeln!(w.out, "      <laneLink from=\"{from}\" to=\"{to}\"/>");
            }
            w.raw("    </connection>\n");
        }
        for (id, seq) in &j.controllers {
            let _ = writeln!(
                w.out,
                "    <controller id=\"{id}\" type=\"0\" sequence=\"{seq}\"/>"
            );
        }
        w.raw("  </junction>\n");
    }
    w.raw("</OpenDRIVE>\n");
    w.out
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_are_compact_and_never_negative_zero() {
        let cases = [
            (1.5, "1.5"),
            (2.0, "2"),
            (-0.0000001, "0"),
            (-3.25, "-3.25"),
            (0.1234567, "0.123457"),
        ];
        for (x, want) in cases {
            let mut s = String::new();
            num(&mut s, x, 6);
            assert_eq!(s, want);
        }
    }
}
