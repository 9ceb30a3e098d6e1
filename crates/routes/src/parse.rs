//! Route XML → [`RouteFile`]. Strict about what it types (numbers must be numbers, required
//! attributes must be there, no unknown elements), so a typo fails loudly with file and line
//! instead of silently dropping a scenario or a keypoint.

use crate::error::RouteFileError;
use crate::model::{
    Param, ParamValue, Route, RouteFile, ScenarioConfig, TriggerPoint, WeatherKeyframe,
};
use crate::Location;
use roxmltree::{Document, Node};
use std::path::{Path, PathBuf};

/// Read and parse a route file.
pub fn read_route_file(path: &Path) -> Result<RouteFile, RouteFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| RouteFileError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    parse_route_file(&text, path)
}

/// Parse route XML text; `file` only names the source in errors.
pub fn parse_route_file(text: &str, file: &Path) -> Result<RouteFile, RouteFileError> {
    let doc = Document::parse(text).map_err(|e| {
        let pos = e.pos();
        RouteFileError::Xml {
            file: file.to_path_buf(),
            line: pos.row,
            column: pos.col,
            message: e.to_string(),
        }
    })?;
    let p = Parser {
        doc: &doc,
        file: file.to_path_buf(),
        line_starts: line_starts(text),
    };
    p.route_file()
}

struct Parser<'a, 'i> {
    doc: &'a Document<'i>,
    file: PathBuf,
    /// Byte offset where each line starts: line numbers by binary search, because
    /// roxmltree's `text_pos_at` rescans the text and would make parsing quadratic.
    line_starts: Vec<usize>,
}

fn line_starts(text: &str) -> Vec<usize> {
    std::iter::once(0)
        .chain(text.match_indices('\n').map(|(i, _)| i + 1))
        .collect()
}

impl<'a, 'i> Parser<'a, 'i> {
    fn line(&self, n: Node) -> u32 {
        let at = n.range().start;
        self.line_starts.partition_point(|&s| s <= at) as u32
    }

    fn structure(&self, n: Node, message: impl Into<String>) -> RouteFileError {
        RouteFileError::Structure {
            file: self.file.clone(),
            line: self.line(n),
            element: n.tag_name().name().to_string(),
            message: message.into(),
        }
    }

    fn attr<'n>(&self, n: Node<'n, 'i>, name: &str) -> Result<&'n str, RouteFileError> {
        n.attribute(name)
            .ok_or_else(|| RouteFileError::MissingAttribute {
                file: self.file.clone(),
                line: self.line(n),
                element: n.tag_name().name().to_string(),
                attribute: name.to_string(),
            })
    }

    fn number_text(&self, n: Node, name: &str, value: &str) -> Result<f64, RouteFileError> {
        match value.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(RouteFileError::NotANumber {
                file: self.file.clone(),
                line: self.line(n),
                element: n.tag_name().name().to_string(),
                attribute: name.to_string(),
                value: value.to_string(),
            }),
        }
    }

    fn number(&self, n: Node, name: &str) -> Result<f64, RouteFileError> {
        let v = self.attr(n, name)?;
        self.number_text(n, name, v)
    }

    fn location(&self, n: Node) -> Result<Location, RouteFileError> {
        Ok(Location::new(
            self.number(n, "x")?,
            self.number(n, "y")?,
            self.number(n, "z")?,
        ))
    }

    fn route_file(&self) -> Result<RouteFile, RouteFileError> {
        let root = self.doc.root_element();
        if root.tag_name().name() != "routes" {
            return Err(self.structure(root, "the root element must be <routes>"));
        }
        let mut routes = Vec::new();
        for n in root.children().filter(Node::is_element) {
            match n.tag_name().name() {
                "route" => routes.push(self.route(n)?),
                other => return Err(self.structure(n, format!("unexpected <{other}> in <routes>"))),
            }
        }
        Ok(RouteFile { routes })
    }

    fn route(&self, n: Node) -> Result<Route, RouteFileError> {
        let id = self.attr(n, "id")?.to_string();
        let town = self.attr(n, "town")?.to_string();
        let road_id = match n.attribute("road_id") {
            None => None,
            Some(v) => Some(
                v.trim()
                    .parse::<u32>()
                    .map_err(|_| RouteFileError::NotANumber {
                        file: self.file.clone(),
                        line: self.line(n),
                        element: "route".into(),
                        attribute: "road_id".into(),
                        value: v.into(),
                    })?,
            ),
        };
        let mut route = Route {
            id,
            town,
            road_id,
            weathers: Vec::new(),
            keypoints: Vec::new(),
            scenarios: Vec::new(),
            line: self.line(n),
        };
        let mut seen_waypoints = false;
        for c in n.children().filter(Node::is_element) {
            match c.tag_name().name() {
                "weathers" => {
                    for w in self.only_children(c, "weather")? {
                        route.weathers.push(self.weather(w)?);
                    }
                }
                "waypoints" => {
                    if seen_waypoints {
                        return Err(self.structure(c, "a route has one <waypoints> list"));
                    }
                    seen_waypoints = true;
                    for p in self.only_children(c, "position")? {
                        route.keypoints.push(self.location(p)?);
                    }
                }
                "scenarios" => {
                    for s in self.only_children(c, "scenario")? {
                        route.scenarios.push(self.scenario(s)?);
                    }
                }
                other => return Err(self.structure(c, format!("unexpected <{other}> in <route>"))),
            }
        }
        if route.keypoints.is_empty() {
            return Err(self.structure(
                n,
                format!("route {} has no <waypoints><position/> keypoints", route.id),
            ));
        }
        Ok(route)
    }

    /// Element children of `n`, all of which must be `<tag>`.
    fn only_children<'n>(
        &self,
        n: Node<'n, 'i>,
        tag: &str,
    ) -> Result<Vec<Node<'n, 'i>>, RouteFileError> {
        let kids: Vec<_> = n.children().filter(Node::is_element).collect();
        for k in &kids {
            if k.tag_name().name() != tag {
                return Err(self.structure(
                    *k,
                    format!(
                        "unexpected <{}> in <{}>",
                        k.tag_name().name(),
                        n.tag_name().name()
                    ),
                ));
            }
        }
        Ok(kids)
    }

    fn weather(&self, n: Node) -> Result<WeatherKeyframe, RouteFileError> {
        let mut w = WeatherKeyframe {
            route_percentage: self.number(n, "route_percentage")?,
            ..Default::default()
        };
        for a in n.attributes() {
            if a.name() == "route_percentage" {
                continue;
            }
            let x = self.number_text(n, a.name(), a.value())?;
            match w.slot(a.name()) {
                Some(slot) => *slot = Some(x),
                None => {
                    return Err(
                        self.structure(n, format!("unknown weather attribute `{}`", a.name()))
                    )
                }
            }
        }
        Ok(w)
    }

    fn scenario(&self, n: Node) -> Result<ScenarioConfig, RouteFileError> {
        let name = self.attr(n, "name")?.to_string();
        let scenario_type = self.attr(n, "type")?.to_string();
        let mut trigger = None;
        let mut params = Vec::new();
        for c in n.children().filter(Node::is_element) {
            if c.tag_name().name() == "trigger_point" {
                if trigger.is_some() {
                    return Err(
                        self.structure(c, format!("scenario {name} has two trigger points"))
                    );
                }
                trigger = Some(TriggerPoint {
                    location: self.location(c)?,
                    yaw_deg: self.number(c, "yaw")?,
                });
            } else {
                params.push(self.param(c)?);
            }
        }
        let trigger = trigger
            .ok_or_else(|| self.structure(n, format!("scenario {name} has no <trigger_point>")))?;
        Ok(ScenarioConfig {
            name,
            scenario_type,
            trigger,
            params,
            line: self.line(n),
        })
    }

    fn param(&self, n: Node) -> Result<Param, RouteFileError> {
        let attributes: Vec<(String, String)> = n
            .attributes()
            .map(|a| (a.name().to_string(), a.value().to_string()))
            .collect();
        let has = |k: &str| n.attribute(k).is_some();
        let value = if let Some(v) = n.attribute("value") {
            classify_value(v)
        } else if has("x") || has("y") || has("z") {
            let yaw_deg = match n.attribute("yaw") {
                Some(v) => Some(self.number_text(n, "yaw", v)?),
                None => None,
            };
            ParamValue::Location {
                location: self.location(n)?,
                yaw_deg,
            }
        } else if has("from") || has("to") {
            ParamValue::Interval {
                from: self.number(n, "from")?,
                to: self.number(n, "to")?,
            }
        } else {
            ParamValue::Other
        };
        Ok(Param {
            name: n.tag_name().name().to_string(),
            value,
            attributes,
            line: self.line(n),
        })
    }
}

/// The typed reading of a `value` attribute: whole number, real number, bool, else text.
fn classify_value(v: &str) -> ParamValue {
    let t = v.trim();
    if let Ok(i) = t.parse::<i64>() {
        return ParamValue::Integer(i);
    }
    match t.parse::<f64>() {
        Ok(x) if x.is_finite() => return ParamValue::Number(x),
        _ => {}
    }
    if t.eq_ignore_ascii_case("true") {
        ParamValue::Bool(true)
    } else if t.eq_ignore_ascii_case("false") {
        ParamValue::Bool(false)
    } else {
        ParamValue::Text(v.to_string())
    }
}
