//! The renderer: static layers + one snapshot -> full-size layer bits / RGB / masks, or the
//! network input drawn straight at 224x224 with area coverage.

use std::sync::Arc;

use priboot_map::Map;
use priboot_snapshot::WorldSnapshot;

use crate::config::BevConfig;
use crate::image::RgbImage;
use crate::layers::{Layer, LAYER_COUNT};
use crate::raster::Rasterizer;
use crate::resize::{area_resize, normalize_crop, IMAGENET_MEAN, IMAGENET_STD};
use crate::scene::Scene;
use crate::statics::StaticLayers;
use crate::view::{Grid, View, FULL_COLS, FULL_ROWS, NET, RESIZED};

/// Sample lines per pixel row of the coverage (network-size) renderer.
const COVERAGE_SUBLINES: usize = 4;

/// The 14 binary masks of a full-size frame: one `u16` per pixel, bit `layer` set where that
/// layer covers the pixel (the original's H x W x 14 0/1 stack, packed).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Masks {
    pub width: usize,
    pub height: usize,
    pub bits: Vec<u16>,
}

impl Masks {
    /// One layer as 0/1 bytes, row-major.
    pub fn layer(&self, layer: Layer) -> Vec<u8> {
        let b = layer.bit();
        self.bits.iter().map(|&p| (p & b != 0) as u8).collect()
    }

    pub fn get(&self, layer: Layer, row: usize, col: usize) -> bool {
        self.bits[row * self.width + col] & layer.bit() != 0
    }
}

/// Draws PRIBOOT's BEV for one map. Holds reusable scratch, so rendering takes `&mut self`;
/// give each thread its own renderer and share the static layers through an `Arc`.
pub struct BevRenderer {
    statics: Arc<StaticLayers>,
    config: BevConfig,
    scene: Scene,
    raster: Rasterizer,
    bits: Vec<u16>,
    cov: Vec<f32>,
    rgb: Vec<f32>,
}

impl BevRenderer {
    /// Builds the map's static layers (once; seconds for a 10 km town) and a renderer.
    pub fn new(map: &Map, config: BevConfig) -> BevRenderer {
        Self::with_static_layers(Arc::new(StaticLayers::build(map)), config)
    }

    pub fn with_static_layers(statics: Arc<StaticLayers>, config: BevConfig) -> BevRenderer {
        BevRenderer {
            statics,
            config,
            scene: Scene::default(),
            raster: Rasterizer::new(),
            bits: Vec::new(),
            cov: Vec::new(),
            rgb: Vec::new(),
        }
    }

    pub fn config(&self) -> &BevConfig {
        &self.config
    }

    pub fn static_layers(&self) -> &Arc<StaticLayers> {
        &self.statics
    }

    fn view(snap: &WorldSnapshot, grid: Grid) -> View {
        let p = &snap.ego.pose;
        View::new(grid, p.location.x, p.location.y, p.yaw_deg)
    }

    /// Rasterises every layer of the full 1000x800 frame into `self.bits`.
    fn draw_bits(&mut self, snap: &WorldSnapshot) {
        let view = Self::view(snap, Grid::full());
        self.scene.build(&self.statics, snap, &view, &self.config.rules);
        let n = FULL_ROWS * FULL_COLS;
        self.bits.clear();
        self.bits.resize(n, 0);
        for sh in &self.scene.shapes {
            let pts = &self.scene.pts[sh.start as usize..(sh.start + sh.len) as usize];
            self.raster
                .fill_bits(pts, &mut self.bits, FULL_COLS, FULL_ROWS, sh.layer.bit(), sh.erase);
        }
    }

    /// The 14 binary masks of the full frame (1000 rows x 800 cols).
    pub fn render_masks(&mut self, snap: &WorldSnapshot) -> Masks {
        self.draw_bits(snap);
        Masks {
            width: FULL_COLS,
            height: FULL_ROWS,
            bits: self.bits.clone(),
        }
    }

    /// The full 1000x800 RGB BEV (`as_rgb`: each pixel takes its top-most layer's colour).
    pub fn render_rgb(&mut self, snap: &WorldSnapshot) -> RgbImage {
        let mut img = RgbImage::new(FULL_COLS, FULL_ROWS);
        self.render_rgb_into(snap, &mut img);
        img
    }

    /// As [`Self::render_rgb`], into an existing 800x1000 image.
    pub fn render_rgb_into(&mut self, snap: &WorldSnapshot, img: &mut RgbImage) {
        assert!(img.width == FULL_COLS && img.height == FULL_ROWS, "full BEV is 800x1000");
        self.draw_bits(snap);
        let lut = self.config.rules.palette.top_lut();
        for (px, &b) in img.data.chunks_exact_mut(3).zip(self.bits.iter()) {
            px.copy_from_slice(&lut[(16 - b.leading_zeros()) as usize]);
        }
    }

    /// The straightforward network input: full RGB, area resize to 256x256, centre crop,
    /// ImageNet normalisation; CHW f32 3x224x224. What the original computes.
    pub fn render_network_input_via_resize(&mut self, snap: &WorldSnapshot) -> Vec<f32> {
        let full = self.render_rgb(snap);
        let small = area_resize(&full, RESIZED, RESIZED);
        let mut out = vec![0f32; 3 * NET * NET];
        normalize_crop(&small, &mut out);
        out
    }

    /// Draws the layers straight into the 224x224 grid with area coverage and composites
    /// them in order into `self.rgb` (planar, 0..255). With `masks`, also writes each
    /// layer's coverage (14x224x224).
    fn draw_network(&mut self, snap: &WorldSnapshot, mut masks: Option<&mut [f32]>) {
        let view = Self::view(snap, Grid::network());
        self.scene.build(&self.statics, snap, &view, &self.config.rules);
        let n = NET * NET;
        self.cov.clear();
        self.cov.resize(n, 0.0);
        self.rgb.clear();
        self.rgb.resize(3 * n, 0.0);
        if let Some(m) = masks.as_deref_mut() {
            m.iter_mut().for_each(|v| *v = 0.0);
        }
        let shapes = &self.scene.shapes;
        let mut i = 0;
        while i < shapes.len() {
            let layer = shapes[i].layer;
            let mut bbox = (usize::MAX, usize::MAX, 0, 0);
            while i < shapes.len() && shapes[i].layer == layer {
                let sh = shapes[i];
                i += 1;
                if sh.erase {
                    continue; // clears only the vehicle mask; the ego layer covers it in RGB
                }
                let pts = &self.scene.pts[sh.start as usize..(sh.start + sh.len) as usize];
                let b = self
                    .raster
                    .fill_coverage(pts, &mut self.cov, NET, NET, COVERAGE_SUBLINES);
                if b.0 < b.2 {
                    bbox = (bbox.0.min(b.0), bbox.1.min(b.1), bbox.2.max(b.2), bbox.3.max(b.3));
                }
            }
            if bbox.0 >= bbox.2 {
                continue;
            }
            let col = self.config.rules.palette.color(layer).map(|c| c as f32);
            let (rgb, cov) = (&mut self.rgb, &mut self.cov);
            for r in bbox.1..bbox.3 {
                for c in bbox.0..bbox.2 {
                    let k = r * NET + c;
                    let a = cov[k].min(1.0);
                    if a > 0.0 {
                        for ch in 0..3 {
                            let p = &mut rgb[ch * n + k];
                            *p += (col[ch] - *p) * a;
                        }
                        if let Some(m) = masks.as_deref_mut() {
                            m[layer.index() * n + k] = a;
                        }
                        cov[k] = 0.0;
                    }
                }
            }
        }
    }

    /// The network input drawn directly at 224x224 (3.2 px/m across, 2.56 px/m along, the
    /// crop of the resize), ImageNet-normalised CHW f32, approximating
    /// [`Self::render_network_input_via_resize`].
    pub fn render_network_input(&mut self, snap: &WorldSnapshot) -> Vec<f32> {
        let mut out = vec![0f32; 3 * NET * NET];
        self.render_network_input_into(snap, &mut out);
        out
    }

    pub fn render_network_input_into(&mut self, snap: &WorldSnapshot, out: &mut [f32]) {
        assert_eq!(out.len(), 3 * NET * NET, "network input is 3x224x224");
        self.draw_network(snap, None);
        let n = NET * NET;
        for ch in 0..3 {
            let (k, b) = (1.0 / (255.0 * IMAGENET_STD[ch]), -IMAGENET_MEAN[ch] / IMAGENET_STD[ch]);
            for (o, &v) in out[ch * n..(ch + 1) * n].iter_mut().zip(&self.rgb[ch * n..(ch + 1) * n]) {
                *o = v * k + b;
            }
        }
    }

    /// The directly drawn 224x224 network view as 8-bit RGB (for looking at it).
    pub fn render_network_rgb(&mut self, snap: &WorldSnapshot) -> RgbImage {
        self.draw_network(snap, None);
        let n = NET * NET;
        let mut img = RgbImage::new(NET, NET);
        for k in 0..n {
            for ch in 0..3 {
                img.data[k * 3 + ch] = self.rgb[ch * n + k].round().clamp(0.0, 255.0) as u8;
            }
        }
        img
    }

    /// The 14-channel mask tensor at the network's size (for the "w/ masks" ablation): each
    /// layer's area coverage in [0, 1], CHW f32 14x224x224, same grid as the network input.
    pub fn render_mask_tensor(&mut self, snap: &WorldSnapshot) -> Vec<f32> {
        let mut out = vec![0f32; LAYER_COUNT * NET * NET];
        self.draw_network(snap, Some(&mut out));
        out
    }
}
