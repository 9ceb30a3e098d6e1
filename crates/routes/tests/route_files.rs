//! Parsing the real route files, the scenario catalogue against them, and bad input.

use priboot_routes::{
    parse_route_file, read_route_file, scenario_type, ParamValue, RouteFile, RouteFileError,
};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn routes_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/routes"
    ))
}

const FILES: [(&str, usize); 5] = [
    ("bench2drive220.xml", 220),
    ("routes_devtest.xml", 2),
    ("routes_training.xml", 90),
    ("routes_training_priboot.xml", 97),
    ("routes_validation.xml", 20),
];

/// Each real file parsed once for all tests of this binary.
fn parsed() -> &'static [(&'static str, RouteFile)] {
    static CELL: OnceLock<Vec<(&'static str, RouteFile)>> = OnceLock::new();
    CELL.get_or_init(|| {
        FILES
            .iter()
            .map(|(name, _)| (*name, read_route_file(&routes_dir().join(name)).unwrap()))
            .collect()
    })
}

fn file(name: &str) -> &'static RouteFile {
    &parsed().iter().find(|(n, _)| *n == name).unwrap().1
}

#[test]
fn every_file_parses_with_the_expected_route_count() {
    for (name, n) in FILES {
        let f = file(name);
        assert_eq!(f.routes.len(), n, "{name}");
        for r in &f.routes {
            assert!(!r.keypoints.is_empty(), "{name} route {}", r.id);
            assert!(!r.scenarios.is_empty(), "{name} route {}", r.id);
        }
    }
}

#[test]
fn every_scenario_type_in_every_file_is_catalogued() {
    let mut seen = std::collections::BTreeSet::new();
    for (name, f) in parsed() {
        for r in &f.routes {
            for s in &r.scenarios {
                assert!(
                    scenario_type(&s.scenario_type).is_some(),
                    "{name} route {} scenario {}: type {} not in the catalogue",
                    r.id,
                    s.name,
                    s.scenario_type
                );
                seen.insert(s.scenario_type.clone());
            }
        }
    }
    // The catalogue holds exactly the types the files use: no stale entries either.
    assert_eq!(seen.len(), priboot_routes::SCENARIO_TYPES.len());
}

#[test]
fn first_training_route_reads_typed() {
    let f = file("routes_training.xml");
    let r = f.route("0").unwrap();
    assert_eq!(r.town, "Town12");
    assert_eq!(r.road_id, None);
    assert_eq!(r.weathers.len(), 2);
    assert_eq!(r.weathers[1].route_percentage, 100.0);
    assert_eq!(r.weathers[1].sun_altitude_angle, Some(15.0));
    assert_eq!(r.weathers[0].fog_distance, None);
    assert_eq!(r.keypoints.len(), 35);
    assert_eq!(
        (r.keypoints[0].x, r.keypoints[0].y, r.keypoints[0].z),
        (983.5, 5382.2, 371.0)
    );
    let s = &r.scenarios[0];
    assert_eq!(
        (s.name.as_str(), s.scenario_type.as_str()),
        ("ParkingExit_1", "ParkingExit")
    );
    assert_eq!(s.trigger.yaw_deg, 90.0);
    assert_eq!(
        s.param("direction"),
        Some(&ParamValue::Text("right".into()))
    );
    assert_eq!(
        s.param("front_vehicle_distance").and_then(|v| v.as_i64()),
        Some(9)
    );
    let s2 = &r.scenarios[1];
    assert_eq!(
        s2.param("frequency").and_then(|v| v.as_interval()),
        Some((40.0, 90.0))
    );
    assert_eq!(
        s2.params[1].attributes,
        vec![("from".into(), "40".into()), ("to".into(), "90".into())]
    );
}

#[test]
fn every_param_shape_gets_a_typed_value() {
    // No parameter in the real files falls through to `Other`, and the location-like
    // elements are read as locations.
    for (name, f) in parsed() {
        for r in &f.routes {
            for s in &r.scenarios {
                for p in &s.params {
                    assert_ne!(p.value, ParamValue::Other, "{name}:{} <{}>", p.line, p.name);
                    if p.name.ends_with("_actor_flow") || p.name.ends_with("_location") {
                        assert!(
                            p.value.as_location().is_some(),
                            "{name}:{} <{}>",
                            p.line,
                            p.name
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn bench2drive_route_has_road_id_and_dense_keypoints() {
    let f = file("bench2drive220.xml");
    let r = f.route("24211").unwrap();
    assert_eq!(r.town, "Town01");
    assert_eq!(r.road_id, Some(6));
    assert_eq!(r.keypoints.len(), 68);
    assert_eq!(r.scenarios.len(), 1);
}

fn parse(text: &str) -> Result<priboot_routes::RouteFile, RouteFileError> {
    parse_route_file(text, Path::new("bad.xml"))
}

const HEAD: &str = "<routes>\n<route id=\"7\" town=\"Town01\">\n<waypoints>\n";

#[test]
fn malformed_xml_names_file_and_line() {
    let e = parse(&format!(
        "{HEAD}<position x=\"1\" y=\"2\" z=\"3\">\n</waypoints></route></routes>"
    ))
    .unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, RouteFileError::Xml { line: 5, .. }), "{msg}");
    assert!(msg.starts_with("bad.xml: malformed XML at line 5"), "{msg}");
}

#[test]
fn missing_attribute_names_element_and_line() {
    let e = parse(&format!(
        "{HEAD}<position x=\"1\" y=\"2\"/>\n</waypoints></route></routes>"
    ))
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "bad.xml: line 4: <position> lacks the required attribute `z`"
    );
    let e = parse("<routes>\n<route id=\"1\">\n</route></routes>").unwrap_err();
    assert_eq!(
        e.to_string(),
        "bad.xml: line 2: <route> lacks the required attribute `town`"
    );
}

#[test]
fn non_numeric_value_names_element_attribute_and_line() {
    let e = parse(&format!(
        "{HEAD}<position x=\"1\" y=\"two\" z=\"3\"/>\n</waypoints></route></routes>"
    ))
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "bad.xml: line 4: <position y=\"two\">: not a number"
    );
    let bad_interval = format!(
        "{HEAD}<position x=\"1\" y=\"2\" z=\"3\"/>\n</waypoints>\n<scenarios>\n\
         <scenario name=\"a\" type=\"Accident\">\n<trigger_point x=\"1\" y=\"2\" z=\"3\" yaw=\"0\"/>\n\
         <frequency from=\"ten\" to=\"20\"/>\n</scenario></scenarios></route></routes>"
    );
    let e = parse(&bad_interval).unwrap_err();
    assert_eq!(
        e.to_string(),
        "bad.xml: line 9: <frequency from=\"ten\">: not a number"
    );
    let e = parse(&format!(
        "{HEAD}<position x=\"1\" y=\"nan\" z=\"3\"/>\n</waypoints></route></routes>"
    ))
    .unwrap_err();
    assert!(matches!(e, RouteFileError::NotANumber { .. }));
}

#[test]
fn structural_problems_are_errors() {
    // A scenario without trigger point.
    let t = format!(
        "{HEAD}<position x=\"1\" y=\"2\" z=\"3\"/>\n</waypoints>\n<scenarios>\n\
         <scenario name=\"a\" type=\"Accident\">\n<distance value=\"5\"/>\n</scenario></scenarios></route></routes>"
    );
    let e = parse(&t).unwrap_err();
    assert_eq!(
        e.to_string(),
        "bad.xml: line 7: <scenario>: scenario a has no <trigger_point>"
    );
    // A route without keypoints.
    let e = parse("<routes><route id=\"3\" town=\"T\"><waypoints/></route></routes>").unwrap_err();
    assert!(e.to_string().contains("route 3 has no <waypoints>"), "{e}");
    // An unknown element (a typo would otherwise drop data silently).
    let e = parse(&format!(
        "{HEAD}<positon x=\"1\" y=\"2\" z=\"3\"/>\n</waypoints></route></routes>"
    ))
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "bad.xml: line 4: <positon>: unexpected <positon> in <waypoints>"
    );
    // A wrong root.
    assert!(parse("<route id=\"1\" town=\"T\"/>").is_err());
    // Unknown weather attribute.
    let e = parse("<routes><route id=\"3\" town=\"T\"><weathers><weather route_percentage=\"0\" fog=\"1\"/></weathers>\
                   <waypoints><position x=\"1\" y=\"2\" z=\"3\"/></waypoints></route></routes>")
        .unwrap_err();
    assert!(
        e.to_string().contains("unknown weather attribute `fog`"),
        "{e}"
    );
}

#[test]
fn value_kinds() {
    let t = format!(
        "{HEAD}<position x=\"1\" y=\"2\" z=\"3\"/>\n</waypoints>\n<scenarios>\n\
         <scenario name=\"a\" type=\"Accident\">\n<trigger_point x=\"1\" y=\"2\" z=\"3\" yaw=\"0\"/>\n\
         <i value=\"40\"/><f value=\"0.4\"/><b value=\"True\"/><s value=\"opposite\"/>\
         <l x=\"1\" y=\"2\" z=\"3\" yaw=\"90\"/><r from=\"1\" to=\"2.5\"/><o/>\n\
         </scenario></scenarios></route></routes>"
    );
    let f = parse(&t).unwrap();
    let s = &f.routes[0].scenarios[0];
    assert_eq!(s.param("i"), Some(&ParamValue::Integer(40)));
    assert_eq!(s.param("f"), Some(&ParamValue::Number(0.4)));
    assert_eq!(s.param("b"), Some(&ParamValue::Bool(true)));
    assert_eq!(s.param("s").and_then(|v| v.as_str()), Some("opposite"));
    assert_eq!(
        s.param("l"),
        Some(&ParamValue::Location {
            location: priboot_routes::Location::new(1.0, 2.0, 3.0),
            yaw_deg: Some(90.0)
        })
    );
    assert_eq!(
        s.param("r"),
        Some(&ParamValue::Interval { from: 1.0, to: 2.5 })
    );
    assert_eq!(s.param("o"), Some(&ParamValue::Other));
    assert_eq!(s.params.len(), 7);
}

#[test]
fn unreadable_file_names_it() {
    let e = read_route_file(Path::new("/nonexistent/routes.xml")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/routes.xml: cannot read"),
        "{e}"
    );
}
