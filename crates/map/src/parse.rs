//! OpenDRIVE XML -> [`OpenDrive`] with roxmltree. Errors name file, element and line.

use roxmltree::{Document, Node};

use crate::error::MapError;
use crate::model::*;
use crate::types::{LaneMarkingColor, LaneMarkingType, LaneType};

struct Ctx<'a> {
    file: &'a str,
    /// Byte offsets of line starts: line numbers by binary search (roxmltree's own
    /// `text_pos_at` rescans the text, quadratic over a whole file).
    line_starts: Vec<usize>,
}

impl<'a> Ctx<'a> {
    fn line(&self, n: Node) -> u32 {
        self.line_starts.partition_point(|&o| o <= n.range().start) as u32
    }

    fn err(&self, n: Node, message: impl Into<String>) -> MapError {
        MapError::Element {
            file: self.file.to_string(),
            line: self.line(n),
            element: n.tag_name().name().to_string(),
            message: message.into(),
        }
    }

    fn req<'n>(&self, n: Node<'n, 'n>, name: &str) -> Result<&'n str, MapError> {
        n.attribute(name)
            .ok_or_else(|| self.err(n, format!("missing required attribute `{name}`")))
    }

    fn num(&self, n: Node, name: &str, v: &str) -> Result<f64, MapError> {
        let x: f64 = v
            .trim()
            .parse()
            .map_err(|_| self.err(n, format!("attribute `{name}`=\"{v}\" is not a number")))?;
        if !x.is_finite() {
            return Err(self.err(n, format!("attribute `{name}`=\"{v}\" is not finite")));
        }
        Ok(x)
    }

    fn f(&self, n: Node, name: &str) -> Result<f64, MapError> {
        let v = self.req(n, name)?;
        self.num(n, name, v)
    }

    /// Optional number with a default.
    fn fo(&self, n: Node, name: &str, default: f64) -> Result<f64, MapError> {
        match n.attribute(name) {
            Some(v) if !v.trim().is_empty() => self.num(n, name, v),
            _ => Ok(default),
        }
    }

    fn int(&self, n: Node, name: &str) -> Result<i64, MapError> {
        let v = self.req(n, name)?;
        let x = self.num(n, name, v)?;
        if x.fract() != 0.0 {
            return Err(self.err(n, format!("attribute `{name}`=\"{v}\" is not an integer")));
        }
        Ok(x as i64)
    }

    fn cubic(&self, n: Node, s_name: &str) -> Result<Cubic, MapError> {
        Ok(Cubic {
            s0: self.f(n, s_name)?,
            a: self.f(n, "a")?,
            b: self.f(n, "b")?,
            c: self.f(n, "c")?,
            d: self.f(n, "d")?,
        })
    }
}

fn children<'a, 'i>(n: Node<'a, 'i>, tag: &'a str) -> impl Iterator<Item = Node<'a, 'i>> + 'a {
    n.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == tag)
}

fn child<'a, 'i>(n: Node<'a, 'i>, tag: &'a str) -> Option<Node<'a, 'i>> {
    children(n, tag).next()
}

fn sort_by_s<T>(v: &mut [T], s: impl Fn(&T) -> f64) {
    v.sort_by(|a, b| s(a).total_cmp(&s(b)));
}

pub(crate) fn parse(file: &str, text: &str) -> Result<OpenDrive, MapError> {
    let doc = Document::parse(text).map_err(|e| MapError::Xml {
        file: file.to_string(),
        message: e.to_string(),
    })?;
    let mut line_starts = vec![0];
    line_starts.extend(memchr_newlines(text));
    let cx = Ctx { file, line_starts };
    let root = doc.root_element();
    if root.tag_name().name() != "OpenDRIVE" {
        return Err(cx.err(root, "root element is not <OpenDRIVE>"));
    }
    let mut odr = OpenDrive::default();
    if let Some(h) = child(root, "header") {
        odr.header = Header {
            name: h.attribute("name").unwrap_or("").to_string(),
            rev_major: cx.fo(h, "revMajor", 1.0)? as u32,
            rev_minor: cx.fo(h, "revMinor", 4.0)? as u32,
            north: cx.fo(h, "north", 0.0)?,
            south: cx.fo(h, "south", 0.0)?,
            east: cx.fo(h, "east", 0.0)?,
            west: cx.fo(h, "west", 0.0)?,
        };
    }
    for r in children(root, "road") {
        odr.roads.push(parse_road(&cx, r)?);
    }
    for j in children(root, "junction") {
        odr.junctions.push(parse_junction(&cx, j)?);
    }
    for c in children(root, "controller") {
        odr.controllers.push(Controller {
            id: cx.req(c, "id")?.to_string(),
            name: c.attribute("name").unwrap_or("").to_string(),
            signals: children(c, "control")
                .map(|k| cx.req(k, "signalId").map(str::to_string))
                .collect::<Result<_, _>>()?,
        });
    }
    Ok(odr)
}

fn memchr_newlines(text: &str) -> impl Iterator<Item = usize> + '_ {
    // match_indices on a char searches with memchr (SIMD), unlike a byte-by-byte filter.
    text.match_indices('\n').map(|(i, _)| i + 1)
}

fn parse_contact(cx: &Ctx, n: Node, v: &str) -> Result<ContactPoint, MapError> {
    match v {
        "start" => Ok(ContactPoint::Start),
        "end" => Ok(ContactPoint::End),
        _ => Err(cx.err(n, format!("contactPoint \"{v}\" is neither start nor end"))),
    }
}

fn parse_road_link(cx: &Ctx, n: Node) -> Result<RoadLink, MapError> {
    let element_type = match cx.req(n, "elementType")? {
        "road" => ElementType::Road,
        "junction" => ElementType::Junction,
        other => return Err(cx.err(n, format!("unknown elementType \"{other}\""))),
    };
    let contact_point = match n.attribute("contactPoint") {
        Some(v) if !v.is_empty() => Some(parse_contact(cx, n, v)?),
        _ => None,
    };
    Ok(RoadLink {
        element_type,
        element_id: cx.int(n, "elementId")?,
        contact_point,
        line: cx.line(n),
    })
}

fn speed_mps(cx: &Ctx, n: Node) -> Result<Option<f64>, MapError> {
    let Some(max) = n.attribute("max") else {
        return Ok(None);
    };
    let v = match max.trim() {
        "no limit" | "undefined" | "" => return Ok(None),
        m => cx.num(n, "max", m)?,
    };
    let k = match n.attribute("unit").unwrap_or("m/s") {
        "m/s" => 1.0,
        "km/h" => 1.0 / 3.6,
        "mph" => 0.447_04,
        other => return Err(cx.err(n, format!("unknown speed unit \"{other}\""))),
    };
    Ok(Some(v * k))
}

fn parse_geometry(cx: &Ctx, g: Node) -> Result<Geometry, MapError> {
    let prim = g
        .children()
        .find(|c| c.is_element())
        .ok_or_else(|| cx.err(g, "geometry without a primitive (line, arc, spiral, ...)"))?;
    let kind = match prim.tag_name().name() {
        "line" => GeometryKind::Line,
        "arc" => GeometryKind::Arc {
            curvature: cx.f(prim, "curvature")?,
        },
        "spiral" => GeometryKind::Spiral {
            curv_start: cx.f(prim, "curvStart")?,
            curv_end: cx.f(prim, "curvEnd")?,
        },
        "poly3" => GeometryKind::Poly3 {
            a: cx.f(prim, "a")?,
            b: cx.f(prim, "b")?,
            c: cx.f(prim, "c")?,
            d: cx.f(prim, "d")?,
        },
        "paramPoly3" => {
            let range = match prim.attribute("pRange").unwrap_or("normalized") {
                "arcLength" => ParamRange::ArcLength,
                "normalized" => ParamRange::Normalized,
                other => return Err(cx.err(prim, format!("unknown pRange \"{other}\""))),
            };
            let mut u = [0.0; 4];
            let mut v = [0.0; 4];
            for (i, k) in ["a", "b", "c", "d"].iter().enumerate() {
                u[i] = cx.f(prim, &format!("{k}U"))?;
                v[i] = cx.f(prim, &format!("{k}V"))?;
            }
            GeometryKind::ParamPoly3 { u, v, range }
        }
        other => return Err(cx.err(prim, format!("unknown geometry type <{other}>"))),
    };
    let length = cx.f(g, "length")?;
    if length < 0.0 {
        return Err(cx.err(g, "negative length"));
    }
    Ok(Geometry {
        s: cx.f(g, "s")?,
        x: cx.f(g, "x")?,
        y: cx.f(g, "y")?,
        hdg: cx.f(g, "hdg")?,
        length,
        kind,
    })
}

fn parse_validity(cx: &Ctx, n: Node) -> Result<Vec<Validity>, MapError> {
    children(n, "validity")
        .map(|v| Ok((cx.int(v, "fromLane")? as i32, cx.int(v, "toLane")? as i32)))
        .collect()
}

fn parse_lane(cx: &Ctx, l: Node) -> Result<Lane, MapError> {
    let id = cx.int(l, "id")? as i32;
    let type_name = l.attribute("type").unwrap_or("none").to_string();
    let lane_type = LaneType::from_xodr(&type_name).unwrap_or(LaneType::NONE);
    let mut lane = Lane {
        id,
        lane_type,
        type_name,
        level: matches!(l.attribute("level"), Some("true") | Some("1")),
        predecessors: vec![],
        successors: vec![],
        widths: vec![],
        road_marks: vec![],
        speeds: vec![],
        line: cx.line(l),
    };
    if let Some(link) = child(l, "link") {
        for p in children(link, "predecessor") {
            lane.predecessors.push(cx.int(p, "id")? as i32);
        }
        for p in children(link, "successor") {
            lane.successors.push(cx.int(p, "id")? as i32);
        }
    }
    for w in children(l, "width") {
        lane.widths.push(cx.cubic(w, "sOffset")?);
    }
    sort_by_s(&mut lane.widths, |c| c.s0);
    for m in children(l, "roadMark") {
        lane.road_marks.push(RoadMark {
            s_offset: cx.f(m, "sOffset")?,
            kind: LaneMarkingType::from_xodr(m.attribute("type").unwrap_or("none")),
            color: LaneMarkingColor::from_xodr(m.attribute("color").unwrap_or("standard")),
            lane_change: m.attribute("laneChange").unwrap_or("").to_ascii_lowercase(),
            width: cx.fo(m, "width", 0.0)?,
            material: m.attribute("material").unwrap_or("").to_string(),
        });
    }
    sort_by_s(&mut lane.road_marks, |m| m.s_offset);
    for sp in children(l, "speed") {
        if let Some(v) = speed_mps(cx, sp)? {
            lane.speeds.push((cx.fo(sp, "sOffset", 0.0)?, v));
        }
    }
    Ok(lane)
}

fn parse_road(cx: &Ctx, r: Node) -> Result<Road, MapError> {
    let id = cx.int(r, "id")?;
    if id < 0 || id > u32::MAX as i64 {
        return Err(cx.err(r, format!("road id {id} out of range")));
    }
    let mut road = Road {
        id: id as u32,
        name: r.attribute("name").unwrap_or("").to_string(),
        length: cx.f(r, "length")?,
        junction: cx.fo(r, "junction", -1.0)? as i32,
        predecessor: None,
        successor: None,
        types: vec![],
        plan_view: vec![],
        elevation: vec![],
        lane_offsets: vec![],
        sections: vec![],
        signals: vec![],
        signal_references: vec![],
        objects: vec![],
        line: cx.line(r),
    };
    if let Some(link) = child(r, "link") {
        if let Some(p) = child(link, "predecessor") {
            road.predecessor = Some(parse_road_link(cx, p)?);
        }
        if let Some(p) = child(link, "successor") {
            road.successor = Some(parse_road_link(cx, p)?);
        }
    }
    for t in children(r, "type") {
        road.types.push(RoadType {
            s: cx.f(t, "s")?,
            kind: t.attribute("type").unwrap_or("").to_string(),
            speed_limit_mps: match child(t, "speed") {
                Some(sp) => speed_mps(cx, sp)?,
                None => None,
            },
        });
    }
    sort_by_s(&mut road.types, |t| t.s);
    let pv = child(r, "planView").ok_or_else(|| cx.err(r, "road without <planView>"))?;
    for g in children(pv, "geometry") {
        road.plan_view.push(parse_geometry(cx, g)?);
    }
    if road.plan_view.is_empty() {
        return Err(cx.err(pv, "planView without geometry"));
    }
    sort_by_s(&mut road.plan_view, |g| g.s);
    if let Some(ep) = child(r, "elevationProfile") {
        for e in children(ep, "elevation") {
            road.elevation.push(cx.cubic(e, "s")?);
        }
    }
    sort_by_s(&mut road.elevation, |c| c.s0);
    let lanes = child(r, "lanes").ok_or_else(|| cx.err(r, "road without <lanes>"))?;
    for o in children(lanes, "laneOffset") {
        road.lane_offsets.push(cx.cubic(o, "s")?);
    }
    sort_by_s(&mut road.lane_offsets, |c| c.s0);
    for sec in children(lanes, "laneSection") {
        let mut ls = LaneSection {
            s: cx.f(sec, "s")?,
            s_end: 0.0,
            single_side: matches!(sec.attribute("singleSide"), Some("true")),
            lanes: vec![],
        };
        for side in ["left", "center", "right"] {
            if let Some(n) = child(sec, side) {
                for l in children(n, "lane") {
                    let lane = parse_lane(cx, l)?;
                    let ok = match side {
                        "left" => lane.id > 0,
                        "right" => lane.id < 0,
                        _ => lane.id == 0,
                    };
                    if !ok {
                        return Err(cx.err(l, format!("lane id {} in <{side}>", lane.id)));
                    }
                    ls.lanes.push(lane);
                }
            }
        }
        ls.lanes.sort_by_key(|l| l.id);
        if ls.lanes.windows(2).any(|w| w[0].id == w[1].id) {
            return Err(cx.err(sec, "duplicate lane id"));
        }
        road.sections.push(ls);
    }
    if road.sections.is_empty() {
        return Err(cx.err(lanes, "lanes without laneSection"));
    }
    sort_by_s(&mut road.sections, |s| s.s);
    for i in 0..road.sections.len() {
        road.sections[i].s_end = road.sections.get(i + 1).map(|n| n.s).unwrap_or(road.length);
    }
    if let Some(sig) = child(r, "signals") {
        for s in children(sig, "signal") {
            road.signals.push(Signal {
                id: cx.req(s, "id")?.to_string(),
                name: s.attribute("name").unwrap_or("").to_string(),
                s: cx.f(s, "s")?,
                t: cx.f(s, "t")?,
                z_offset: cx.fo(s, "zOffset", 0.0)?,
                h_offset: cx.fo(s, "hOffset", 0.0)?,
                pitch: cx.fo(s, "pitch", 0.0)?,
                roll: cx.fo(s, "roll", 0.0)?,
                dynamic: matches!(s.attribute("dynamic"), Some("yes") | Some("true")),
                orientation: s.attribute("orientation").unwrap_or("none").to_string(),
                country: s.attribute("country").unwrap_or("").to_string(),
                kind: s.attribute("type").unwrap_or("").to_string(),
                subtype: s.attribute("subtype").unwrap_or("").to_string(),
                value: match s.attribute("value") {
                    Some(v) if !v.trim().is_empty() => Some(cx.num(s, "value", v)?),
                    _ => None,
                },
                unit: s.attribute("unit").unwrap_or("").to_string(),
                height: cx.fo(s, "height", 0.0)?,
                width: cx.fo(s, "width", 0.0)?,
                validity: parse_validity(cx, s)?,
                line: cx.line(s),
            });
        }
        for s in children(sig, "signalReference") {
            road.signal_references.push(SignalReference {
                id: cx.req(s, "id")?.to_string(),
                s: cx.f(s, "s")?,
                t: cx.f(s, "t")?,
                orientation: s.attribute("orientation").unwrap_or("none").to_string(),
                validity: parse_validity(cx, s)?,
                line: cx.line(s),
            });
        }
    }
    if let Some(objs) = child(r, "objects") {
        for o in children(objs, "object") {
            let mut obj = Object {
                id: cx.req(o, "id")?.to_string(),
                name: o.attribute("name").unwrap_or("").to_string(),
                kind: o.attribute("type").unwrap_or("").to_string(),
                s: cx.f(o, "s")?,
                t: cx.f(o, "t")?,
                z_offset: cx.fo(o, "zOffset", 0.0)?,
                hdg: cx.fo(o, "hdg", 0.0)?,
                pitch: cx.fo(o, "pitch", 0.0)?,
                roll: cx.fo(o, "roll", 0.0)?,
                orientation: o.attribute("orientation").unwrap_or("none").to_string(),
                length: cx.fo(o, "length", 0.0)?,
                width: cx.fo(o, "width", 0.0)?,
                height: cx.fo(o, "height", 0.0)?,
                radius: cx.fo(o, "radius", 0.0)?,
                outline_local: vec![],
                outline_road: vec![],
                line: cx.line(o),
            };
            // <outline> directly (1.4) or inside <outlines> (1.5+).
            let outlines = child(o, "outline").into_iter().chain(
                child(o, "outlines")
                    .into_iter()
                    .flat_map(|n| children(n, "outline")),
            );
            for ol in outlines {
                for c in children(ol, "cornerLocal") {
                    obj.outline_local.push(CornerLocal {
                        u: cx.f(c, "u")?,
                        v: cx.f(c, "v")?,
                        z: cx.fo(c, "z", 0.0)?,
                        height: cx.fo(c, "height", 0.0)?,
                    });
                }
                for c in children(ol, "cornerRoad") {
                    obj.outline_road.push(CornerRoad {
                        s: cx.f(c, "s")?,
                        t: cx.f(c, "t")?,
                        dz: cx.fo(c, "dz", 0.0)?,
                        height: cx.fo(c, "height", 0.0)?,
                    });
                }
            }
            road.objects.push(obj);
        }
    }
    Ok(road)
}

fn parse_junction(cx: &Ctx, j: Node) -> Result<Junction, MapError> {
    let mut out = Junction {
        id: cx.int(j, "id")? as i32,
        name: j.attribute("name").unwrap_or("").to_string(),
        connections: vec![],
        controllers: vec![],
        line: cx.line(j),
    };
    for c in children(j, "connection") {
        let incoming = cx.int(c, "incomingRoad")?;
        let connecting = cx.int(c, "connectingRoad")?;
        let contact = parse_contact(cx, c, cx.req(c, "contactPoint")?)?;
        let mut conn = Connection {
            id: c.attribute("id").unwrap_or("").to_string(),
            incoming_road: incoming as u32,
            connecting_road: connecting as u32,
            contact_point: contact,
            lane_links: vec![],
            line: cx.line(c),
        };
        for ll in children(c, "laneLink") {
            conn.lane_links
                .push((cx.int(ll, "from")? as i32, cx.int(ll, "to")? as i32));
        }
        out.connections.push(conn);
    }
    for c in children(j, "controller") {
        out.controllers.push(cx.req(c, "id")?.to_string());
    }
    Ok(out)
}
