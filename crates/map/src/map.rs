//! The built map: the parsed file plus a flat lane table, lane links and a spatial index.

use std::collections::HashMap;
use std::path::Path;

use crate::error::MapError;
use crate::index::SpatialIndex;
use crate::model::OpenDrive;
use crate::signals::SignalInfo;
use crate::types::LaneType;

/// One lane of one lane section, flat; `Map::lane(wp.lane_index)`.
#[derive(Clone, Debug, PartialEq)]
pub struct LaneInfo {
    /// Index into `opendrive().roads`.
    pub road_index: u32,
    pub road_id: u32,
    pub section_index: u32,
    pub lane_id: i32,
    pub lane_type: LaneType,
    /// Section start and end s on the road reference line.
    pub s0: f64,
    pub s1: f64,
    /// Junction id of the road, -1 outside junctions.
    pub junction_id: i32,
    /// Index of the lane in `opendrive().roads[road_index].sections[section_index].lanes`.
    pub raw_index: u32,
    /// CARLA's next / previous lanes (in driving direction): ranges into `Map::links`.
    pub(crate) next: (u32, u32),
    pub(crate) prev: (u32, u32),
}

/// Axis-aligned bounds of all lane borders, CARLA frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MapBounds {
    pub min_x: f64,
    pub min_y: f64,
    pub max_x: f64,
    pub max_y: f64,
}

/// A loaded OpenDRIVE map. Build once (O(n log n)), query many times; `Send + Sync`.
#[derive(Debug)]
pub struct Map {
    pub(crate) name: String,
    pub(crate) odr: OpenDrive,
    pub(crate) road_by_id: HashMap<u32, u32>,
    pub(crate) lanes: Vec<LaneInfo>,
    /// Per road, per section: index of its first lane (id ascending) in `lanes`.
    pub(crate) section_first_lane: Vec<Vec<u32>>,
    pub(crate) links: Vec<u32>,
    pub(crate) index: SpatialIndex,
    pub(crate) signals: Vec<SignalInfo>,
    /// Problems the loader worked around (links to lanes that do not exist), one line each.
    pub(crate) warnings: Vec<String>,
    /// Road indices in libcarla's iteration order (see `carla_order`).
    pub(crate) carla_road_order: Vec<u32>,
}

impl Map {
    /// Reads and builds a `.xodr` file; the map's name is the file stem.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Map, MapError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| MapError::Io {
            file: file.clone(),
            source,
        })?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        Self::build(name, &file, &text)
    }

    /// Builds from OpenDRIVE text (as `carla.Map(name, xodr_text)`); errors name `name`.
    pub fn from_xodr_str(name: &str, text: &str) -> Result<Map, MapError> {
        Self::build(name.to_string(), name, text)
    }

    fn build(name: String, file: &str, text: &str) -> Result<Map, MapError> {
        let odr = crate::parse::parse(file, text)?;
        crate::build::build_map(name, file, odr)
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// The parsed file, OpenDRIVE frame.
    pub fn opendrive(&self) -> &OpenDrive {
        &self.odr
    }

    /// Flat lane table (every lane of every section, centre lanes excluded).
    pub fn lanes(&self) -> &[LaneInfo] {
        &self.lanes
    }

    pub fn lane(&self, lane_index: u32) -> &LaneInfo {
        &self.lanes[lane_index as usize]
    }

    /// Road by OpenDRIVE id.
    pub fn road(&self, road_id: u32) -> Option<&crate::model::Road> {
        self.road_by_id
            .get(&road_id)
            .map(|&i| &self.odr.roads[i as usize])
    }

    pub fn junction(&self, junction_id: i32) -> Option<&crate::model::Junction> {
        self.odr.junctions.iter().find(|j| j.id == junction_id)
    }

    /// Problems the loader worked around, with file and line (e.g. a lane link to a lane
    /// that does not exist, which libcarla ignores too).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Signals (traffic lights, stop signs, speed limits, ...), CARLA frame.
    pub fn signals(&self) -> &[SignalInfo] {
        &self.signals
    }
}

impl Map {
    /// Heap bytes of the built structures, by part, for memory reports (the parsed model,
    /// [`Map::opendrive`], is not counted here).
    #[doc(hidden)]
    pub fn heap_breakdown(&self) -> Vec<(&'static str, usize)> {
        let mut v = self.index.heap_bytes();
        let lanes = self.lanes.capacity() * std::mem::size_of::<LaneInfo>()
            + self.links.capacity() * 4
            + self
                .section_first_lane
                .iter()
                .map(|f| f.capacity() * 4 + 24)
                .sum::<usize>();
        v.push(("lane table and links", lanes));
        v
    }
}
