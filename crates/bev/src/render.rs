//! The renderer: static layers + one snapshot -> full-size layer bits / RGB / masks, or the
//! network input drawn straight at 224x224 with area coverage.

use std::sync::Arc;

use priboot_map::Map;
use priboot_snapshot::WorldSnapshot;

use crate::config::BevConfig;
use crate::coverage::{CoverageAccumulator, Run};
use crate::image::RgbImage;
use crate::layers::{Layer, LAYER_COUNT};
use crate::raster::Rasterizer;
use crate::resize::{area_resize, normalize_crop, IMAGENET_MEAN, IMAGENET_STD};
use crate::scene::Scene;
use crate::statics::StaticLayers;
use crate::view::{Grid, View, FULL_COLS, FULL_ROWS, NET, RESIZED};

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
    top: Vec<u8>,
    acc: CoverageAccumulator,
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
            top: Vec::new(),
            acc: CoverageAccumulator::new(NET, NET),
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
        self.scene
            .build(&self.statics, snap, &view, &self.config.rules);
        let n = FULL_ROWS * FULL_COLS;
        self.bits.clear();
        self.bits.resize(n, 0);
        for sh in &self.scene.shapes {
            let pts = &self.scene.pts[sh.start as usize..(sh.start + sh.len) as usize];
            self.raster.fill_bits(
                pts,
                &mut self.bits,
                FULL_COLS,
                FULL_ROWS,
                sh.layer.bit(),
                sh.erase,
            );
        }
    }

    /// The full frame's polygons (layer, erase, full-image pixel vertices) in draw order; for
    /// benchmarking other rasterisers on the same geometry.
    #[doc(hidden)]
    pub fn full_frame_polygons(
        &mut self,
        snap: &WorldSnapshot,
    ) -> Vec<(Layer, bool, Vec<[f32; 2]>)> {
        self.frame_polygons(snap, Grid::full())
    }

    #[doc(hidden)]
    pub fn frame_polygons(
        &mut self,
        snap: &WorldSnapshot,
        grid: Grid,
    ) -> Vec<(Layer, bool, Vec<[f32; 2]>)> {
        let view = Self::view(snap, grid);
        self.scene
            .build(&self.statics, snap, &view, &self.config.rules);
        self.scene
            .shapes
            .iter()
            .map(|sh| {
                (
                    sh.layer,
                    sh.erase,
                    self.scene.pts[sh.start as usize..(sh.start + sh.len) as usize].to_vec(),
                )
            })
            .collect()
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
        assert!(
            img.width == FULL_COLS && img.height == FULL_ROWS,
            "full BEV is 800x1000"
        );
        let view = Self::view(snap, Grid::full());
        self.scene
            .build(&self.statics, snap, &view, &self.config.rules);
        // Shapes come in layer order, so painting layer index + 1 leaves the top-most layer
        // (the erase of the hero only matters for the vehicle mask: the ego covers it).
        self.top.clear();
        self.top.resize(FULL_ROWS * FULL_COLS, 0);
        for sh in self.scene.shapes.iter().filter(|s| !s.erase) {
            let pts = &self.scene.pts[sh.start as usize..(sh.start + sh.len) as usize];
            self.raster
                .fill_value(pts, &mut self.top, FULL_COLS, FULL_ROWS, sh.layer as u8 + 1);
        }
        let lut = self.config.rules.palette.top_lut();
        let lut: [u32; 17] = lut.map(|c| u32::from_le_bytes([c[0], c[1], c[2], 0]));
        // Four pixels (12 bytes) per step as three little-endian words.
        for (out, idx) in img.data.chunks_exact_mut(12).zip(self.top.chunks_exact(4)) {
            let (a, b) = (lut[idx[0] as usize], lut[idx[1] as usize]);
            let (c, d) = (lut[idx[2] as usize], lut[idx[3] as usize]);
            out[0..4].copy_from_slice(&(a | b << 24).to_le_bytes());
            out[4..8].copy_from_slice(&(b >> 8 | c << 16).to_le_bytes());
            out[8..12].copy_from_slice(&(c >> 16 | d << 8).to_le_bytes());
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
    /// them in order into `rgb`'s target (planar 3x224x224). With `masks`, also writes each
    /// layer's coverage (14x224x224).
    ///
    /// The RGB target receives `value * scale[ch] + offset[ch]`: compositing is a convex
    /// combination, so it can run directly on ImageNet-normalised values.
    fn draw_network(
        &mut self,
        snap: &WorldSnapshot,
        rgb: RgbTarget<'_>,
        scale: [f32; 3],
        offset: [f32; 3],
        mut masks: Option<&mut [f32]>,
    ) {
        let view = Self::view(snap, Grid::network());
        self.scene
            .build(&self.statics, snap, &view, &self.config.rules);
        let n = NET * NET;
        let mut dst = match rgb {
            RgbTarget::Into(d) => Some(d),
            RgbTarget::Own => {
                self.rgb.resize(3 * n, 0.0);
                Some(&mut self.rgb[..])
            }
            RgbTarget::None => None,
        };
        if let Some(dst) = dst.as_deref_mut() {
            for ch in 0..3 {
                dst[ch * n..(ch + 1) * n].fill(offset[ch]);
            }
        }
        if let Some(m) = masks.as_deref_mut() {
            m.fill(0.0);
        }
        let shapes = &self.scene.shapes;
        let mut i = 0;
        while i < shapes.len() {
            let layer = shapes[i].layer;
            while i < shapes.len() && shapes[i].layer == layer {
                let sh = shapes[i];
                i += 1;
                if !sh.erase {
                    // The hero erase only clears the full-size vehicle mask.
                    self.acc.add_polygon(
                        &self.scene.pts[sh.start as usize..(sh.start + sh.len) as usize],
                    );
                }
            }
            let c8 = self.config.rules.palette.color(layer);
            let col: [f32; 3] = std::array::from_fn(|ch| c8[ch] as f32 * scale[ch] + offset[ch]);
            let mut planes = dst.as_deref_mut().map(|d| {
                let (r, rest) = d.split_at_mut(n);
                let (g, b) = rest.split_at_mut(n);
                (r, g, b)
            });
            let mut plane = masks
                .as_deref_mut()
                .map(|m| &mut m[layer.index() * n..(layer.index() + 1) * n]);
            self.acc.drain(|k0, run| {
                let m = match run {
                    Run::Cells(c) => c.len(),
                    Run::Constant(n, _) => n,
                };
                if let Some(p) = plane.as_deref_mut() {
                    match run {
                        Run::Cells(a) => p[k0..k0 + m].copy_from_slice(a),
                        Run::Constant(n, a) => p[k0..k0 + n].fill(a),
                    }
                }
                let Some((r, g, b)) = planes.as_mut() else {
                    return;
                };
                let (r, g, b) = (&mut r[k0..k0 + m], &mut g[k0..k0 + m], &mut b[k0..k0 + m]);
                // Channel by channel, with the colour in locals: loops the compiler vectorises.
                match run {
                    Run::Cells(a) => {
                        for (dst, c) in [(r, col[0]), (g, col[1]), (b, col[2])] {
                            for (v, &a) in dst.iter_mut().zip(a) {
                                *v += (c - *v) * a;
                            }
                        }
                    }
                    // Inside a shape: the layer's colour.
                    Run::Constant(_, a) if a >= 1.0 => {
                        r.fill(col[0]);
                        g.fill(col[1]);
                        b.fill(col[2]);
                    }
                    Run::Constant(_, a) => {
                        for (dst, c) in [(r, col[0]), (g, col[1]), (b, col[2])] {
                            dst.iter_mut().for_each(|v| *v += (c - *v) * a);
                        }
                    }
                }
            });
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

    /// As [`Self::render_network_input`], into `out` (3x224x224), compositing in place.
    pub fn render_network_input_into(&mut self, snap: &WorldSnapshot, out: &mut [f32]) {
        assert_eq!(out.len(), 3 * NET * NET, "network input is 3x224x224");
        let (scale, offset) = Self::normalisation();
        self.draw_network(snap, RgbTarget::Into(out), scale, offset, None);
    }

    /// As [`Self::render_network_input_into`] (the same bits), for an `out` that is not in
    /// cache, such as a slot of the dataset loader's 38.5 MB batch: composites in the
    /// renderer's own buffer (which stays in cache from frame to frame) and writes `out`
    /// once, with streaming stores. Filling the background and blending every layer in
    /// such an `out` costs ~0.04-0.06 ms a frame more in cache misses (`cargo bench -p
    /// priboot-bev -- direct`, batch rows); into a buffer that is in cache (one reused
    /// buffer) the extra copy makes this path the slower one.
    pub fn render_network_input_streamed_into(&mut self, snap: &WorldSnapshot, out: &mut [f32]) {
        assert_eq!(out.len(), 3 * NET * NET, "network input is 3x224x224");
        let (scale, offset) = Self::normalisation();
        self.draw_network(snap, RgbTarget::Own, scale, offset, None);
        stream_copy(&self.rgb, out);
    }

    /// ImageNet normalisation as `value * scale + offset` per channel of 0..255 values.
    fn normalisation() -> ([f32; 3], [f32; 3]) {
        (
            std::array::from_fn(|ch| 1.0 / (255.0 * IMAGENET_STD[ch])),
            std::array::from_fn(|ch| -IMAGENET_MEAN[ch] / IMAGENET_STD[ch]),
        )
    }

    /// The directly drawn 224x224 network view as 8-bit RGB (for looking at it).
    pub fn render_network_rgb(&mut self, snap: &WorldSnapshot) -> RgbImage {
        self.draw_network(snap, RgbTarget::Own, [1.0; 3], [0.0; 3], None);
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
        self.render_mask_tensor_into(snap, &mut out);
        out
    }

    /// As [`Self::render_mask_tensor`], into `out` (14x224x224), without compositing the
    /// RGB view nobody reads (the loader's mask samples: no 2.8 MB tensor allocated,
    /// zeroed and copied per sample).
    pub fn render_mask_tensor_into(&mut self, snap: &WorldSnapshot, out: &mut [f32]) {
        assert_eq!(
            out.len(),
            LAYER_COUNT * NET * NET,
            "mask tensor is 14x224x224"
        );
        self.draw_network(snap, RgbTarget::None, [1.0; 3], [0.0; 3], Some(out));
    }
}

/// Where [`BevRenderer::draw_network`] composites the RGB view.
enum RgbTarget<'a> {
    /// The caller's planar 3x224x224 buffer.
    Into(&'a mut [f32]),
    /// The renderer's own buffer (`BevRenderer::rgb`).
    Own,
    /// Nowhere: only the masks are wanted.
    None,
}

/// `dst.copy_from_slice(src)` with non-temporal stores where the target has them: the
/// destination's lines are written without being read into the cache first (and do not
/// evict the renderer's buffers).
fn stream_copy(src: &[f32], dst: &mut [f32]) {
    assert_eq!(src.len(), dst.len(), "stream_copy lengths");
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_loadu_ps, _mm_sfence, _mm_stream_ps};
        // Elements before the first 16-byte boundary, and the 4-element groups after it.
        let head = dst.as_ptr().align_offset(16).min(dst.len());
        let body = (dst.len() - head) / 4 * 4;
        dst[..head].copy_from_slice(&src[..head]);
        let (s, d) = (src[head..].as_ptr(), dst[head..].as_mut_ptr());
        let mut i = 0;
        while i < body {
            // SAFETY: SSE is part of x86-64's baseline; i + 4 <= body <= len - head, so
            // both accesses lie inside the slices (src and dst have the same length); the
            // load is unaligned, the store's address is 16-byte aligned (head above).
            unsafe { _mm_stream_ps(d.add(i), _mm_loadu_ps(s.add(i))) };
            i += 4;
        }
        // SAFETY: SSE baseline; orders the streaming stores before any later store.
        unsafe { _mm_sfence() };
        dst[head + body..].copy_from_slice(&src[head + body..]);
    }
    #[cfg(not(target_arch = "x86_64"))]
    dst.copy_from_slice(src);
}
