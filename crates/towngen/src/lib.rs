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
