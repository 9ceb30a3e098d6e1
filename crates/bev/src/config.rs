//! Presets: `faithful` reproduces the original's drawing rules, quirks included; `priboot`
//! fixes the quirks. Every difference between the two is a field of [`Rules`].

use crate::layers::Palette;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Preset {
    /// PRIBOOT's BEV as its code draws it (the distribution its network was trained on).
    Faithful,
    /// Ours: the same layers and geometry with the quirks fixed (see [`Rules`]).
    Priboot,
}

impl Preset {
    pub fn parse(s: &str) -> Option<Preset> {
        match s {
            "faithful" => Some(Preset::Faithful),
            "priboot" => Some(Preset::Priboot),
            _ => None,
        }
    }
}

/// The drawing rules a preset stands for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rules {
    pub palette: Palette,
    /// Pedestrian boxes are scaled by this (original: 5x, `PEDESTRIAN_SCALE`).
    pub pedestrian_scale: f64,
    /// ... and their half sizes are at least this, metres (0 = no floor).
    pub pedestrian_min_half_m: f64,
    /// Motorbikes in the bike layer (the original's substring test puts them with vehicles).
    pub motorbikes_as_bikes: bool,
    /// Lights as a band over the stop lines they govern, instead of a disc at the pole.
    pub lights_on_stop_lines: bool,
    /// Apply the 25 m height filter to construction props and lights too (the original
    /// filters only vehicles, bikes, pedestrians and their arrows).
    pub z_filter_props_and_lights: bool,
    /// Clear the ego's box from the vehicle mask after drawing vehicles (the original fills
    /// the hero with 0, which also erases other vehicles' pixels under it; invisible in RGB
    /// because the ego layer is drawn above).
    pub erase_hero_from_vehicles: bool,
    /// The original drops a velocity whose *signed* component exceeds 35 m/s (its teleport
    /// filter); `false` tests the magnitude of each component instead.
    pub signed_teleport_filter: bool,
}

impl Rules {
    pub fn of(preset: Preset) -> Rules {
        match preset {
            Preset::Faithful => Rules {
                palette: Palette::faithful(),
                pedestrian_scale: 5.0,
                pedestrian_min_half_m: 0.0,
                motorbikes_as_bikes: false,
                lights_on_stop_lines: false,
                z_filter_props_and_lights: false,
                erase_hero_from_vehicles: true,
                signed_teleport_filter: true,
            },
            Preset::Priboot => Rules {
                palette: Palette::priboot(),
                pedestrian_scale: 1.0,
                pedestrian_min_half_m: 0.5,
                motorbikes_as_bikes: true,
                lights_on_stop_lines: true,
                z_filter_props_and_lights: true,
                erase_hero_from_vehicles: false,
                signed_teleport_filter: false,
            },
        }
    }
}

/// Renderer configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BevConfig {
    pub preset: Preset,
    pub rules: Rules,
}

impl BevConfig {
    pub fn new(preset: Preset) -> BevConfig {
        BevConfig {
            preset,
            rules: Rules::of(preset),
        }
    }
}

impl Default for BevConfig {
    fn default() -> Self {
        BevConfig::new(Preset::Faithful)
    }
}
