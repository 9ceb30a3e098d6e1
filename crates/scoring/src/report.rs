//! Score tables for people (aligned text, Markdown), for spreadsheets (CSV) and for tools (JSON).

use crate::infraction::InfractionKind;
use crate::messages::python_float_repr;
use crate::score::{GlobalScore, RouteScore};
use serde::Serialize;
use std::fmt::Write;
use std::str::FromStr;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputFormat {
    Table,
    Markdown,
    Csv,
    Json,
}

impl FromStr for OutputFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "table" => Ok(OutputFormat::Table),
            "markdown" | "md" => Ok(OutputFormat::Markdown),
            "csv" => Ok(OutputFormat::Csv),
            "json" => Ok(OutputFormat::Json),
            _ => Err(format!(
                "unknown format `{s}` (expected table, markdown, csv or json)"
            )),
        }
    }
}

/// Rows of strings with a header: the one shape every text format is drawn from.
#[derive(Debug, Clone, Default)]
pub struct Table {
    pub headers: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    pub fn to_text(&self) -> String {
        let widths: Vec<usize> = (0..self.headers.len())
            .map(|c| {
                std::iter::once(&self.headers[c])
                    .chain(self.rows.iter().map(|r| &r[c]))
                    .map(|s| s.chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = String::new();
        let line = |out: &mut String, cells: &[String]| {
            let parts: Vec<String> = cells
                .iter()
                .zip(&widths)
                .enumerate()
                .map(|(i, (c, w))| {
                    // First column (labels) left-aligned, numbers right-aligned.
                    if i == 0 {
                        format!("{c:<w$}")
                    } else {
                        format!("{c:>w$}")
                    }
                })
                .collect();
            let _ = writeln!(out, "{}", parts.join("  ").trim_end());
        };
        line(&mut out, &self.headers);
        let rule: Vec<String> = widths.iter().map(|w| "-".repeat(*w)).collect();
        line(&mut out, &rule);
        for r in &self.rows {
            line(&mut out, r);
        }
        out
    }

    pub fn to_markdown(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "| {} |", self.headers.join(" | "));
        let align: Vec<&str> = (0..self.headers.len())
            .map(|i| if i == 0 { "---" } else { "---:" })
            .collect();
        let _ = writeln!(out, "| {} |", align.join(" | "));
        for r in &self.rows {
            let _ = writeln!(out, "| {} |", r.join(" | "));
        }
        out
    }

    pub fn to_csv(&self) -> String {
        let quote = |s: &String| {
            if s.contains([',', '"', '\n']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s.clone()
            }
        };
        let mut out = String::new();
        for r in std::iter::once(&self.headers).chain(&self.rows) {
            let cells: Vec<String> = r.iter().map(quote).collect();
            let _ = writeln!(out, "{}", cells.join(","));
        }
        out
    }
}

fn column_header(kind: InfractionKind) -> String {
    if kind == InfractionKind::OutsideRouteLanes {
        format!("{} km", kind.column())
    } else {
        kind.column().to_string()
    }
}

/// The paper's table: DS, IRS, RC, IP, then the per-km infraction columns (O.R in km, as LB).
pub fn global_table(label: &str, g: &GlobalScore) -> Table {
    let mut headers: Vec<String> = ["", "DS", "IRS", "RC", "IP"].map(String::from).to_vec();
    headers.extend(
        InfractionKind::PAPER_COLUMNS
            .iter()
            .map(|&k| column_header(k)),
    );
    let mut mean = vec![
        label.to_string(),
        python_float_repr(g.driving_score.mean),
        python_float_repr(g.infraction_rate_score.mean),
        python_float_repr(g.route_completion.mean),
        python_float_repr(g.infraction_penalty.mean),
    ];
    mean.extend(
        InfractionKind::PAPER_COLUMNS
            .iter()
            .map(|&k| python_float_repr(g.infractions.get(k))),
    );
    let mut std = vec![
        "std dev".to_string(),
        python_float_repr(g.driving_score.std_dev),
        python_float_repr(g.infraction_rate_score.std_dev),
        python_float_repr(g.route_completion.std_dev),
        python_float_repr(g.infraction_penalty.std_dev),
    ];
    std.extend(InfractionKind::PAPER_COLUMNS.iter().map(|_| String::new()));
    Table {
        headers,
        rows: vec![mean, std],
    }
}

/// One row per route: scores, then the number of events of each kind.
pub fn per_route_table(routes: &[RouteScore]) -> Table {
    let mut headers: Vec<String> = ["route", "status", "length m", "DS", "IRS", "RC", "IP"]
        .map(String::from)
        .to_vec();
    headers.extend(InfractionKind::PAPER_COLUMNS.iter().map(|&k| {
        if k == InfractionKind::OutsideRouteLanes {
            "O.R m".to_string()
        } else {
            format!("#{}", k.column())
        }
    }));
    let rows = routes
        .iter()
        .map(|r| {
            let mut row = vec![
                r.route_id.clone(),
                r.status.clone(),
                format!("{:.1}", r.route_length_m),
                format!("{:.3}", r.driving_score),
                format!("{:.3}", r.infraction_rate_score),
                format!("{:.2}", r.route_completion),
                format!("{:.4}", r.infraction_penalty),
            ];
            row.extend(InfractionKind::PAPER_COLUMNS.iter().map(|&k| {
                if k == InfractionKind::OutsideRouteLanes {
                    format!("{:.1}", r.outside_lanes_m)
                } else {
                    r.counts.get(k).to_string()
                }
            }));
            row
        })
        .collect();
    Table { headers, rows }
}

#[derive(Serialize)]
struct JsonMeanStd {
    mean: f64,
    std_dev: f64,
}

#[derive(Serialize)]
struct JsonGlobal<'a> {
    penalties: &'a str,
    lambda: f64,
    routes_scored: usize,
    routes_planned: u64,
    km_driven: f64,
    driving_score: JsonMeanStd,
    infraction_rate_score: JsonMeanStd,
    route_completion: JsonMeanStd,
    infraction_penalty: JsonMeanStd,
    /// Per km driven; `outside_route_lanes` in km.
    infractions: crate::results::InfractionRates,
    status: &'a str,
}

#[derive(Serialize)]
struct JsonRoute<'a> {
    route_id: &'a str,
    status: &'a str,
    route_length_m: f64,
    driving_score: f64,
    infraction_rate_score: f64,
    route_completion: f64,
    infraction_penalty: f64,
    infraction_counts: std::collections::BTreeMap<&'static str, u64>,
    outside_route_lanes_m: f64,
}

#[derive(Serialize)]
struct JsonReport<'a> {
    global: JsonGlobal<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    routes: Option<Vec<JsonRoute<'a>>>,
}

pub fn to_json(g: &GlobalScore, routes: &[RouteScore], per_route: bool) -> String {
    let ms = |m: &crate::score::MeanStd| JsonMeanStd {
        mean: m.mean,
        std_dev: m.std_dev,
    };
    let report = JsonReport {
        global: JsonGlobal {
            penalties: g.rules.preset.name(),
            lambda: g.rules.lambda,
            routes_scored: routes.len(),
            routes_planned: g.planned_routes,
            km_driven: g.km_driven,
            driving_score: ms(&g.driving_score),
            infraction_rate_score: ms(&g.infraction_rate_score),
            route_completion: ms(&g.route_completion),
            infraction_penalty: ms(&g.infraction_penalty),
            infractions: g.infractions,
            status: &g.status,
        },
        routes: per_route.then(|| {
            routes
                .iter()
                .map(|r| JsonRoute {
                    route_id: &r.route_id,
                    status: &r.status,
                    route_length_m: r.route_length_m,
                    driving_score: r.driving_score,
                    infraction_rate_score: r.infraction_rate_score,
                    route_completion: r.route_completion,
                    infraction_penalty: r.infraction_penalty,
                    infraction_counts: InfractionKind::ALL
                        .iter()
                        .map(|&k| (k.json_key(), *r.counts.get(k)))
                        .collect(),
                    outside_route_lanes_m: r.outside_lanes_m,
                })
                .collect()
        }),
    };
    let mut s = serde_json::to_string_pretty(&report).unwrap_or_default();
    s.push('\n');
    s
}
