//! A scripted actor that walks (or rides) straight ahead at constant speed: scenario_runner's
//! `KeepVelocity` with a distance and a duration, as the crossing pedestrians and the
//! turning-route cyclist use it. A pedestrian the ego hit stops where it is.

use crate::world::{World, DT_S};

/// One straight crossing of a scripted actor.
#[derive(Clone, Debug)]
pub struct Crossing {
    /// The scripted actor's id.
    pub id: u64,
    /// Direction of motion, degrees (CARLA frame).
    pub heading_deg: f64,
    pub speed_mps: f64,
    /// Stop after this distance…
    pub distance_m: f64,
    /// …or after this long in motion, whichever comes first.
    pub duration_s: f64,
    /// Wait this long before starting (PedestrianCrossing's idle times).
    pub delay_s: f64,
    elapsed_s: f64,
    travelled_m: f64,
    finished: bool,
}

impl Crossing {
    pub fn new(id: u64, heading_deg: f64, speed_mps: f64, distance_m: f64) -> Crossing {
        Crossing {
            id,
            heading_deg,
            speed_mps,
            distance_m,
            duration_s: distance_m / speed_mps.max(1e-6),
            delay_s: 0.0,
            elapsed_s: 0.0,
            travelled_m: 0.0,
            finished: false,
        }
    }

    pub fn with_delay(mut self, delay_s: f64) -> Crossing {
        self.delay_s = delay_s;
        self
    }

    /// Metres walked so far.
    pub fn travelled_m(&self) -> f64 {
        self.travelled_m
    }

    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// Moves the actor by one tick; true once the crossing is over (the actor stays where it
    /// stopped: removing it is the scenario's call). A missing actor counts as finished.
    pub fn step(&mut self, world: &mut World) -> bool {
        if self.finished {
            return true;
        }
        let Some(a) = world.scripted_mut(self.id) else {
            self.finished = true;
            return true;
        };
        self.elapsed_s += DT_S;
        if self.elapsed_s <= self.delay_s {
            a.velocity = [0.0, 0.0];
            return false;
        }
        if a.hit {
            // Knocked down: it lies still until the crossing time is up.
            a.velocity = [0.0, 0.0];
        } else {
            let (s, c) = self.heading_deg.to_radians().sin_cos();
            let step = self.speed_mps * DT_S;
            a.pose[0] += c * step;
            a.pose[1] += s * step;
            a.pose[3] = self.heading_deg;
            a.velocity = [c * self.speed_mps, s * self.speed_mps];
            self.travelled_m += step;
        }
        if self.travelled_m >= self.distance_m || self.elapsed_s - self.delay_s >= self.duration_s {
            a.velocity = [0.0, 0.0];
            self.finished = true;
        }
        self.finished
    }
}
