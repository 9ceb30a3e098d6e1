//! Bad input gives a clear error naming file, element and line; never a panic.

use priboot_map::{Map, MapError};

/// A one-road map; `geometry` is the primitive, `link` the road's <link> content.
fn road_map(geometry: &str, link: &str, road_attrs: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<OpenDRIVE>
  <header revMajor="1" revMinor="4"/>
  <road {road_attrs} id="1" junction="-1">
    <link>{link}</link>
    <planView>
      <geometry s="0" x="0" y="0" hdg="0" length="10">
        {geometry}
      </geometry>
    </planView>
    <lanes>
      <laneSection s="0">
        <center><lane id="0" type="none"/></center>
        <right><lane id="-1" type="driving"><width sOffset="0" a="3.5" b="0" c="0" d="0"/></lane></right>
      </laneSection>
    </lanes>
  </road>
</OpenDRIVE>
"#
    )
}

fn err(text: &str) -> (MapError, String) {
    let e = Map::from_xodr_str("bad.xodr", text).expect_err("must fail");
    let msg = e.to_string();
    (e, msg)
}

#[test]
fn good_map_loads() {
    let m = Map::from_xodr_str("ok.xodr", &road_map("<line/>", "", r#"length="10""#)).unwrap();
    assert_eq!(m.lanes().len(), 1);
}

#[test]
fn malformed_xml() {
    let (e, msg) = err("<OpenDRIVE><road></OpenDRIVE>");
    assert!(matches!(e, MapError::Xml { .. }), "{msg}");
    assert!(msg.starts_with("bad.xodr: malformed XML"), "{msg}");
    assert!(msg.contains("1:"), "position in the message: {msg}");
}

#[test]
fn missing_required_attribute() {
    let (e, msg) = err(&road_map("<line/>", "", r#"name="no length""#));
    match e {
        MapError::Element { line, element, .. } => {
            assert_eq!(line, 4);
            assert_eq!(element, "road");
        }
        other => panic!("{other:?}"),
    }
    assert!(
        msg.contains("bad.xodr:4: <road>: missing required attribute `length`"),
        "{msg}"
    );
}

#[test]
fn bad_number() {
    let text = road_map("<line/>", "", r#"length="ten""#);
    let (_, msg) = err(&text);
    assert!(
        msg.contains("bad.xodr:4: <road>") && msg.contains("not a number"),
        "{msg}"
    );
}

#[test]
fn unknown_geometry() {
    let (e, msg) = err(&road_map(r#"<clothoid k="1"/>"#, "", r#"length="10""#));
    assert!(matches!(e, MapError::Element { line: 8, .. }), "{msg}");
    assert!(msg.contains("<clothoid>: unknown geometry type"), "{msg}");
}

#[test]
fn missing_arc_curvature() {
    let (_, msg) = err(&road_map("<arc/>", "", r#"length="10""#));
    assert!(
        msg.contains("bad.xodr:8: <arc>: missing required attribute `curvature`"),
        "{msg}"
    );
}

#[test]
fn link_to_missing_road() {
    let link = r#"<successor elementType="road" elementId="99" contactPoint="start"/>"#;
    let (e, msg) = err(&road_map("<line/>", link, r#"length="10""#));
    assert!(matches!(e, MapError::Element { line: 5, .. }), "{msg}");
    assert!(
        msg.contains("road 1 links to road 99, which is not in the file"),
        "{msg}"
    );
}

#[test]
fn link_to_missing_junction() {
    let link = r#"<predecessor elementType="junction" elementId="7"/>"#;
    let (_, msg) = err(&road_map("<line/>", link, r#"length="10""#));
    assert!(
        msg.contains("bad.xodr:5: <predecessor>") || msg.contains("bad.xodr:5: <link>"),
        "{msg}"
    );
    assert!(msg.contains("junction 7"), "{msg}");
}

#[test]
fn lane_link_to_missing_lane_is_a_warning() {
    // libcarla ignores such links (Town07 has them); we keep the map and report it.
    let text = road_map("<line/>", "", r#"length="10""#).replace(
        r#"<lane id="-1" type="driving">"#,
        r#"<lane id="-1" type="driving"><link><successor id="-5"/></link>"#,
    );
    let link = r#"<successor elementType="road" elementId="1" contactPoint="start"/>"#;
    let text = text.replace("<link></link>", &format!("<link>{link}</link>"));
    let m = Map::from_xodr_str("w.xodr", &text).unwrap();
    assert_eq!(m.warnings().len(), 1, "{:?}", m.warnings());
    assert!(m.warnings()[0].contains("linked lane -5 does not exist"));
}

#[test]
fn missing_file() {
    let e = Map::from_file("/nonexistent/town.xodr").unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/town.xodr: cannot read"),
        "{e}"
    );
}

#[test]
fn not_opendrive() {
    let (_, msg) = err("<html/>");
    assert!(msg.contains("root element is not <OpenDRIVE>"), "{msg}");
}
