//! Procedural OpenDRIVE town generator: priboot's embedded default map.
//!
//! `generate_town(&TownSpec::new(2000.0, 1))` returns the text of an OpenDRIVE 1.4 file laid out
//! like CARLA's own towns: a jittered grid of streets (straight or S-curved, 1-3 lanes per
//! direction, some with parking lanes, all with curbs and sidewalks) inside a two-lane ring road,
//! four-way and T junctions with a connecting road for every straight/left/right movement,
//! traffic lights (type 1000001, with controllers) or stop signs (type 206) referenced from the
//! connecting roads, speed-limit signs (type 274, km/h) and crosswalk objects. The same spec
//! always gives byte-identical text.
//!
//! ```
//! use priboot_towngen::{generate_town_with_summary, parse_size, TownSpec};
//! let spec = TownSpec::new(parse_size("500m")?, 1);
//! let (xodr, summary) = generate_town_with_summary(&spec)?;
//! assert!(xodr.starts_with("<?xml") && summary.junctions > 0);
//! # Ok::<(), priboot_towngen::TownGenError>(())
//! ```
//!
//! `TownSpec::default()` is the project's default town: 2 km, seed 1.
//!
//! Layout of the crate: `spec` (inputs, errors), `layout` (the seeded plan), `build` (OpenDRIVE
//! records), `xodr` (text), with `geom` and `profile` as helpers.

mod build;
mod geom;
mod layout;
mod model;
mod profile;
mod spec;
mod xodr;

pub use build::TownSummary;
pub use spec::{parse_size, TownGenError, TownSpec, MAX_SIZE_M, MIN_SIZE_M};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The OpenDRIVE text of the town described by `spec`.
pub fn generate_town(spec: &TownSpec) -> Result<String, TownGenError> {
    generate_town_with_summary(spec).map(|(text, _)| text)
}

/// The OpenDRIVE text plus counts of what it contains.
pub fn generate_town_with_summary(spec: &TownSpec) -> Result<(String, TownSummary), TownGenError> {
    spec.validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let grid = layout::plan(spec, &mut rng);
    let (net, mut summary) = build::build(&grid)?;
    // About 2.4 kB of text per road; reserving avoids regrowing a 10 km town's buffer.
    let text = xodr::write(&net, &spec.name, 2600 * net.roads.len());
    summary.size_m = spec.size_m;
    summary.bytes = text.len();
    Ok((text, summary))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_text_holds_what_the_summary_counts() {
        let (text, s) = generate_town_with_summary(&TownSpec::new(900.0, 5)).unwrap();
        let count = |pat: &str| text.matches(pat).count();
        assert_eq!(count("<road "), s.roads);
        assert_eq!(count("<junction "), s.junctions);
        assert_eq!(count("type=\"1000001\""), s.traffic_lights);
        assert_eq!(count("type=\"206\""), s.stop_signs);
        assert_eq!(count("type=\"274\""), s.speed_signs);
        assert_eq!(count("type=\"crosswalk\""), s.crosswalks);
        // One controller per traffic light, referenced from its junction.
        assert_eq!(count("<controller name="), s.traffic_lights);
        assert_eq!(count("<controller id="), s.traffic_lights);
        assert!(count("type=\"parking\"") > 0 && count("type=\"sidewalk\"") > 0);
        assert!(count("<arc ") > 0 && count("type=\"solid solid\"") > 0);
        assert!(text.starts_with("<?xml") && text.ends_with("</OpenDRIVE>\n"));
        assert_eq!(s.bytes, text.len());
    }

    #[test]
    fn speed_limits_and_lane_counts_vary() {
        let text = generate_town(&TownSpec::new(2000.0, 1)).unwrap();
        for v in [30, 40, 50, 60] {
            assert!(
                text.contains(&format!("value=\"{v}\" unit=\"km/h\"")),
                "no {v} km/h sign"
            );
        }
        for id in [
            "id=\"-1\" type=\"driving\"",
            "id=\"-2\" type=\"driving\"",
            "id=\"-3\" type=\"driving\"",
        ] {
            assert!(text.contains(id), "no street with lane {id}");
        }
    }

    #[test]
    fn bad_specs_are_errors_not_panics() {
        assert!(matches!(
            generate_town(&TownSpec::new(50.0, 1)),
            Err(TownGenError::SizeOutOfRange { .. })
        ));
        let mut spec = TownSpec::new(1000.0, 1);
        spec.downtown_block_m = (50.0, 60.0);
        assert!(matches!(
            generate_town(&spec),
            Err(TownGenError::BadSpec(_))
        ));
    }
}
