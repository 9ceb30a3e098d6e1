//! The GPS copy of the route the Leaderboard gives agents (`location_route_to_gps`): a
//! spherical-Mercator conversion around the map's geo reference (`+lat_0` / `+lon_0` of the
//! OpenDRIVE header's `<geoReference>`, defaults 42.0 / 2.0), with CARLA's y negated.

use crate::dense::{DenseRoute, RoadOption};
use priboot_map::Location;

/// Equatorial radius the Leaderboard uses, metres.
const EARTH_RADIUS_EQUA_M: f64 = 6_378_137.0;

/// Map geo reference in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoReference {
    pub lat_ref_deg: f64,
    pub lon_ref_deg: f64,
}

impl Default for GeoReference {
    /// The Leaderboard's fallback when the map has no geo reference.
    fn default() -> Self {
        GeoReference {
            lat_ref_deg: 42.0,
            lon_ref_deg: 2.0,
        }
    }
}

impl GeoReference {
    /// From the text of an OpenDRIVE `<geoReference>` (a PROJ string): the values of
    /// `+lat_0=` and `+lon_0=`, each falling back to the default when absent or unreadable.
    pub fn from_proj_string(proj: &str) -> GeoReference {
        let mut g = GeoReference::default();
        for item in proj.split_whitespace() {
            if let Some(v) = item.strip_prefix("+lat_0=") {
                g.lat_ref_deg = v.parse().unwrap_or(g.lat_ref_deg);
            } else if let Some(v) = item.strip_prefix("+lon_0=") {
                g.lon_ref_deg = v.parse().unwrap_or(g.lon_ref_deg);
            }
        }
        g
    }

    /// From a whole `.xodr` document's text (header `<geoReference>`); the default when the
    /// element is missing or the text is not XML.
    pub fn from_xodr_str(xodr: &str) -> GeoReference {
        let Ok(doc) = roxmltree::Document::parse(xodr) else {
            return GeoReference::default();
        };
        doc.descendants()
            .find(|n| n.has_tag_name("geoReference"))
            .and_then(|n| n.text())
            .map(GeoReference::from_proj_string)
            .unwrap_or_default()
    }
}

/// One GPS point: latitude and longitude in degrees, z copied in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpsPoint {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub z: f64,
}

/// LB `_location_to_gps`.
pub fn location_to_gps(geo: GeoReference, loc: Location) -> GpsPoint {
    let scale = geo.lat_ref_deg.to_radians().cos();
    let r = EARTH_RADIUS_EQUA_M * scale;
    let mx = scale * geo.lon_ref_deg * std::f64::consts::PI * EARTH_RADIUS_EQUA_M / 180.0 + loc.x;
    let my = r
        * ((90.0 + geo.lat_ref_deg) * std::f64::consts::PI / 360.0)
            .tan()
            .ln()
        - loc.y;
    GpsPoint {
        lat_deg: 360.0 * (my / r).exp().atan() / std::f64::consts::PI - 90.0,
        lon_deg: mx * 180.0 / (std::f64::consts::PI * r),
        z: loc.z,
    }
}

impl DenseRoute {
    /// The GPS route handed to agents, point for point.
    pub fn gps_route(&self, geo: GeoReference) -> Vec<(GpsPoint, RoadOption)> {
        self.points
            .iter()
            .map(|p| (location_to_gps(geo, p.location()), p.option))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proj_string_and_defaults() {
        let g = GeoReference::from_proj_string("+proj=tmerc +lat_0=49.5 +lon_0=8.25 +k=1");
        assert_eq!((g.lat_ref_deg, g.lon_ref_deg), (49.5, 8.25));
        let g = GeoReference::from_proj_string("+proj=tmerc +lat_0=0 +lon_0=0");
        assert_eq!((g.lat_ref_deg, g.lon_ref_deg), (0.0, 0.0));
        assert_eq!(
            GeoReference::from_proj_string("+proj=tmerc"),
            GeoReference::default()
        );
        let x = "<OpenDRIVE><header><geoReference><![CDATA[+lat_0=1.5 +lon_0=-3]]></geoReference></header></OpenDRIVE>";
        let g = GeoReference::from_xodr_str(x);
        assert_eq!((g.lat_ref_deg, g.lon_ref_deg), (1.5, -3.0));
        assert_eq!(
            GeoReference::from_xodr_str("<OpenDRIVE/>"),
            GeoReference::default()
        );
    }

    #[test]
    fn conversion_matches_values_computed_with_the_python_formula() {
        // Expected values printed by the Leaderboard's `_location_to_gps` formula in Python.
        let g = location_to_gps(GeoReference::default(), Location::new(0.0, 0.0, 1.0));
        assert!((g.lat_deg - 42.0).abs() < 1e-9 && (g.lon_deg - 2.0).abs() < 1e-9);
        assert_eq!(g.z, 1.0);
        let g = location_to_gps(GeoReference::default(), Location::new(100.0, 200.0, 0.0));
        assert!(
            (g.lat_deg - 41.998_203_344_068_71).abs() < 1e-9,
            "{}",
            g.lat_deg
        );
        assert!(
            (g.lon_deg - 2.001_208_802_447_817).abs() < 1e-9,
            "{}",
            g.lon_deg
        );
        let zero = GeoReference {
            lat_ref_deg: 0.0,
            lon_ref_deg: 0.0,
        };
        let g = location_to_gps(zero, Location::new(1000.0, -500.0, 0.0));
        assert!(
            (g.lat_deg - 0.004_491_576_415_986_742).abs() < 1e-9,
            "{}",
            g.lat_deg
        );
        assert!(
            (g.lon_deg - 0.008_983_152_841_195_214).abs() < 1e-9,
            "{}",
            g.lon_deg
        );
    }
}
