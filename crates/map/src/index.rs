//! Spatial index over lane-centre segments (rstar), as libcarla's segment R-tree.
//! IN PROGRESS: filled by `queries::build_map`.

#[derive(Debug, Default)]
pub(crate) struct SpatialIndex {}
