//! Spatial index over lane-centre segments (rstar). IN PROGRESS.

use crate::map::Map;

#[derive(Debug, Default)]
pub(crate) struct SpatialIndex {}

impl SpatialIndex {
    pub(crate) fn build(_map: &Map) -> SpatialIndex {
        SpatialIndex {}
    }
}
