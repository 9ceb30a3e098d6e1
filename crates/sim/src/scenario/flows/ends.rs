//! End conditions of the flow scenarios (scenario_runner's trigger atomics):
//! `WaitEndIntersection`, `DriveDistance`, `InTriggerDistanceToLocation` and
//! `WaitUntilInFrontPosition`, evaluated on the ego once per tick.

use crate::scenario::ScenarioCtx;

/// Ego in, then out of a junction (any, or the given one).
#[derive(Clone, Debug, Default)]
pub struct WaitEndIntersection {
    pub junction_id: Option<i32>,
    inside: bool,
    /// Latched: a finished condition stays finished (py_trees does not re-tick it).
    done: bool,
}

impl WaitEndIntersection {
    pub fn new(junction_id: Option<i32>) -> Self {
        WaitEndIntersection {
            junction_id,
            inside: false,
            done: false,
        }
    }

    /// True once the ego has left the junction it entered.
    pub fn update(&mut self, ctx: &ScenarioCtx<'_>) -> bool {
        if self.done {
            return true;
        }
        let w = &*ctx.world;
        let Some(lp) = w.ego_lane() else {
            return false;
        };
        let j = w.graph().path(lp.path).junction_id;
        if !self.inside {
            if j >= 0 && self.junction_id.is_none_or(|id| id == j) {
                self.inside = true;
            }
            false
        } else {
            self.done = j < 0;
            self.done
        }
    }

    pub fn inside(&self) -> bool {
        self.inside
    }
}

/// Ego odometer since the condition started.
#[derive(Clone, Debug)]
pub struct DriveDistance {
    pub target_m: f64,
    driven_m: f64,
    last: Option<[f64; 2]>,
}

impl DriveDistance {
    pub fn new(target_m: f64) -> Self {
        DriveDistance {
            target_m,
            driven_m: 0.0,
            last: None,
        }
    }

    /// True once the ego drove more than the target.
    pub fn update(&mut self, ctx: &ScenarioCtx<'_>) -> bool {
        let e = ctx.world.ego();
        if let Some([x, y]) = self.last {
            self.driven_m += (e.x - x).hypot(e.y - y);
        }
        self.last = Some([e.x, e.y]);
        self.driven_m > self.target_m
    }

    pub fn driven_m(&self) -> f64 {
        self.driven_m
    }
}

/// How a flow scenario ends (besides its ScenarioTimeout).
#[derive(Clone, Debug)]
pub enum End {
    /// Leave a junction, then drive some metres (the junction turns).
    JunctionThenDrive(WaitEndIntersection, DriveDistance),
    /// Leave a junction.
    Junction(WaitEndIntersection),
    /// Come within `dist_m` of any of the points (x, y).
    NearAny { points: Vec<[f64; 2]>, dist_m: f64 },
    /// Be in front of a pose (x, y, yaw) and within `dist_m` of it.
    InFront { pose: [f64; 3], dist_m: f64 },
    /// Drive some metres.
    Drive(DriveDistance),
}

impl End {
    /// True when the scenario is over.
    pub fn update(&mut self, ctx: &ScenarioCtx<'_>) -> bool {
        match self {
            End::JunctionThenDrive(j, d) => {
                // The odometer starts once the junction is behind (a py_trees Sequence).
                j.update(ctx) && d.update(ctx)
            }
            End::Junction(j) => j.update(ctx),
            End::NearAny { points, dist_m } => {
                let e = ctx.world.ego();
                points
                    .iter()
                    .any(|p| (e.x - p[0]).hypot(e.y - p[1]) < *dist_m)
            }
            End::InFront { pose, dist_m } => {
                let e = ctx.world.ego();
                let (s, c) = pose[2].to_radians().sin_cos();
                let (dx, dy) = (e.x - pose[0], e.y - pose[1]);
                c * dx + s * dy > 0.0 && dx.hypot(dy) < *dist_m
            }
            End::Drive(d) => d.update(ctx),
        }
    }
}
