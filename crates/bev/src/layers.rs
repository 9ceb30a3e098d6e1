//! The 14 BEV layers of PRIBOOT (channel order = compositing order) and THE colour table.
//!
//! This is the only place colours live: the full-size RGB, the network input and the mask PNGs
//! all read [`Palette`].

/// One BEV layer. The discriminant is the channel index of the mask tensor and the draw order
/// (0 drawn first, 13 on top), as PRIBOOT's `BirdViewMasks`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Layer {
    Road = 0,
    Route = 1,
    Lanes = 2,
    Vehicles = 3,
    Emergency = 4,
    Bikes = 5,
    Ego = 6,
    GreenLights = 7,
    YellowLights = 8,
    RedLights = 9,
    Pedestrians = 10,
    Stops = 11,
    Constructions = 12,
    Arrows = 13,
}

/// Number of layers (channels of the mask tensor).
pub const LAYER_COUNT: usize = 14;

impl Layer {
    /// All layers in draw order.
    pub const ALL: [Layer; LAYER_COUNT] = [
        Layer::Road,
        Layer::Route,
        Layer::Lanes,
        Layer::Vehicles,
        Layer::Emergency,
        Layer::Bikes,
        Layer::Ego,
        Layer::GreenLights,
        Layer::YellowLights,
        Layer::RedLights,
        Layer::Pedestrians,
        Layer::Stops,
        Layer::Constructions,
        Layer::Arrows,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    /// Bit of this layer in a per-pixel `u16` layer set.
    pub fn bit(self) -> u16 {
        1 << (self as u16)
    }

    /// Lower-case name, used for mask file names (`03_vehicles.png`).
    pub fn name(self) -> &'static str {
        match self {
            Layer::Road => "road",
            Layer::Route => "route",
            Layer::Lanes => "lanes",
            Layer::Vehicles => "vehicles",
            Layer::Emergency => "emergency",
            Layer::Bikes => "bikes",
            Layer::Ego => "ego",
            Layer::GreenLights => "green_lights",
            Layer::YellowLights => "yellow_lights",
            Layer::RedLights => "red_lights",
            Layer::Pedestrians => "pedestrians",
            Layer::Stops => "stops",
            Layer::Constructions => "constructions",
            Layer::Arrows => "arrows",
        }
    }
}

/// RGB colour per layer; the background is black.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Palette {
    pub colors: [[u8; 3]; LAYER_COUNT],
}

/// The original's `colors.py` values. The bike entry is SKY_BLUE: the dict first says
/// TURQUOISE_BLUE and a later duplicate key overrides it.
const FAITHFUL: [[u8; 3]; LAYER_COUNT] = [
    [105, 105, 105], // road: DIM_GRAY
    [180, 180, 180], // route: LIGHT_GRAY
    [255, 255, 255], // lanes: WHITE
    [65, 105, 225],  // vehicles: ROYAL_BLUE
    [0, 0, 128],     // emergency: NAVY_BLUE
    [114, 159, 207], // bikes: SKY_BLUE
    [152, 255, 152], // ego: MINT_GREEN
    [0, 255, 0],     // green lights
    [255, 255, 0],   // yellow lights
    [255, 0, 0],     // red lights
    [173, 127, 168], // pedestrians: VIOLET
    [255, 0, 255],   // stops: MAGENTA
    [252, 175, 62],  // constructions: ORANGE
    [34, 139, 34],   // arrows: FOREST_GREEN
];

/// Bikes take the TURQUOISE_BLUE the original meant to give them; sky blue sat too close to
/// the vehicles' royal blue once the image is averaged down to the network's size.
const TURQUOISE_BLUE: [u8; 3] = [0, 206, 209];

impl Palette {
    pub const fn faithful() -> Palette {
        Palette { colors: FAITHFUL }
    }

    pub const fn priboot() -> Palette {
        let mut colors = FAITHFUL;
        colors[Layer::Bikes as usize] = TURQUOISE_BLUE;
        Palette { colors }
    }

    pub fn color(&self, layer: Layer) -> [u8; 3] {
        self.colors[layer.index()]
    }

    /// Colour of the top-most layer of a per-pixel layer set (black when empty), indexed by
    /// `16 - set.leading_zeros()`.
    pub(crate) fn top_lut(&self) -> [[u8; 3]; 17] {
        let mut lut = [[0u8; 3]; 17];
        for (i, c) in self.colors.iter().enumerate() {
            lut[i + 1] = *c;
        }
        lut
    }
}
