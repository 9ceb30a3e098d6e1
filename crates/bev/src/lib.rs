//! PRIBOOT's bird's-eye view (BEV): 14 layers (road, route, lane markings, vehicles,
//! emergency vehicles, bikes, ego, green/yellow/red lights, pedestrians, stop area,
//! construction props, motion arrows) drawn from a [`priboot_map::Map`] and a
//! [`priboot_snapshot::WorldSnapshot`].
//!
//! ```no_run
//! # fn demo(map: &priboot_map::Map, snap: &priboot_snapshot::WorldSnapshot) {
//! use priboot_bev::{BevConfig, BevRenderer, Preset};
//! let mut bev = BevRenderer::new(map, BevConfig::new(Preset::Faithful));
//! let rgb = bev.render_rgb(snap); // 1000 rows x 800 cols, ego at (700, 400), heading up
//! let x = bev.render_network_input(snap); // CHW f32 3x224x224, ImageNet-normalised
//! # }
//! ```
//!
//! Geometry: 10 px/m, ego at row 700 / column 400, heading up, its right on the image's
//! right. The network input is the original's area resize to 256x256 and centre crop 224,
//! drawn directly on that grid with area coverage ([`BevRenderer::render_network_input`]),
//! or computed the original's way ([`BevRenderer::render_network_input_via_resize`]).
//!
//! Static layers are vector geometry culled with an R-tree ([`StaticLayers`]): memory grows
//! with the lane network, not with the town's area.

mod config;
mod coverage;
pub mod demo;
mod error;
mod image;
mod layers;
mod raster;
mod render;
mod resize;
mod scene;
mod statics;
mod view;

pub use config::{BevConfig, Preset, Rules};
pub use error::BevError;
pub use image::{write_png, RgbImage};
pub use layers::{Layer, Palette, LAYER_COUNT};
pub use raster::Rasterizer;
pub use render::{BevRenderer, Masks};
pub use resize::{area_resize, normalize_crop, IMAGENET_MEAN, IMAGENET_STD};
pub use scene::{ROUTE_POINTS, Z_FILTER_M};
pub use statics::StaticLayers;
pub use view::{Grid, View, EGO_COL, EGO_ROW, FULL_COLS, FULL_ROWS, NET, PX_PER_M, RESIZED};
