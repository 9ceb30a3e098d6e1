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
//!
//! # Presets: the original's quirks
//!
//! | quirk of the original | `faithful` | `priboot` |
//! |---|---|---|
//! | pedestrians' boxes enlarged 5x | kept | true box, half sizes at least 0.5 m (stays visible at 224 px) |
//! | bike colour: the dict's later SKY_BLUE overrides TURQUOISE_BLUE, close to the vehicles' blue | SKY_BLUE | TURQUOISE_BLUE |
//! | motorbikes fail the bike substring test and are drawn as vehicles (thick arrows too) | vehicles | bikes |
//! | lights are 1.2 m discs at the pole, beside the road | kept | 1 m band over each stop line the light governs (disc at the pole when it has none) |
//! | construction props and lights escape the 25 m height filter (underground scenario props show) | kept | filtered |
//! | the hero is filled with 0 in the vehicle mask, erasing other vehicles under it | kept (masks only; the ego layer hides it in RGB) | not erased |
//! | teleport filter tests the *signed* velocity components (> 35 m/s) | kept | tests their magnitude |
//!
//! Both presets keep: driving lanes only, the 5 px road outline, markings by road-mark type
//! (solid, broken 1 m / 2 m, double lines 0.5 m apart, drawn from each lane's side so a
//! double centre line shows as three lines), no markings in junctions, boxes from the actor
//! transform (bounding-box offsets ignored), the 150-point 3 m route, arrows of 2.7 px per
//! m/s with 5 / 3 px tips, `static.prop.mesh` (LB2.0's parked-car meshes) not drawn.
//!
//! Where this differs from the original's pixels: shapes are rasterised straight in the ego
//! frame from exact (unrounded) vertices with pixel-centre sampling, where the original
//! draws into a world-aligned window with integer vertices and rotates it with nearest
//! sampling; OpenCV's inclusive polygon boundary (up to half a pixel per side) is not
//! reproduced, and broken lines are phased per lane section rather than per topology segment.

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
