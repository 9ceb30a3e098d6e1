//! Decoding of one packet payload into the frame's typed lists. Fixed-size records are checked
//! against the payload size first, so a wrong count or size is an error, never a misread.

use crate::bytes::Cursor;
use crate::frame::Frame;
use crate::packet::PacketId;
use crate::types::*;

/// Why a payload could not be decoded: where in the payload, and what.
#[derive(Debug)]
pub(crate) struct Bad {
    pub at: usize,
    pub detail: String,
}

fn short(c: &Cursor<'_>, what: &str) -> Bad {
    Bad {
        at: c.pos(),
        detail: format!("payload too short for {what}"),
    }
}

/// Checks `u16 count` + `count * rec` bytes and calls `f` on each record.
fn fixed<'a, T>(
    payload: &'a [u8],
    rec: usize,
    out: &mut Vec<T>,
    f: impl Fn(&mut Cursor<'a>) -> Option<T>,
) -> Result<(), Bad> {
    let mut c = Cursor::new(payload);
    let n = c.u16().ok_or_else(|| short(&c, "the record count"))? as usize;
    let need = 2 + n * rec;
    if payload.len() != need {
        return Err(Bad {
            at: 0,
            detail: format!(
                "{n} records of {rec} bytes need {need} bytes, packet has {}",
                payload.len()
            ),
        });
    }
    out.reserve(n);
    for _ in 0..n {
        let item = f(&mut c).ok_or_else(|| short(&c, "a record"))?;
        out.push(item);
    }
    Ok(())
}

fn single_f64(payload: &[u8]) -> Result<f64, Bad> {
    if payload.len() != 8 {
        return Err(Bad {
            at: 0,
            detail: format!("expected 8 bytes, packet has {}", payload.len()),
        });
    }
    Cursor::new(payload).f64().ok_or(Bad {
        at: 0,
        detail: "payload too short".into(),
    })
}

fn bbox(c: &mut Cursor<'_>) -> Option<BoundingBox> {
    Some(BoundingBox {
        actor_id: c.u32()?,
        origin_m: Vec3::from_cm(c.vec3()?),
        extent_m: Vec3::from_cm(c.vec3()?),
    })
}

/// Decodes a known packet (not frame start) into `frame`. Returns `Ok(false)` when the packet
/// is known but its contents are not decoded (the caller records it as skipped).
pub(crate) fn decode(id: PacketId, payload: &[u8], frame: &mut Frame) -> Result<bool, Bad> {
    match id {
        // The reader opens frames itself and never passes frame start here.
        PacketId::FrameStart => {
            return Err(Bad {
                at: 0,
                detail: "frame start inside a frame".into(),
            })
        }
        PacketId::FrameEnd => {
            if !payload.is_empty() {
                return Err(Bad {
                    at: 0,
                    detail: format!("frame end must be empty, has {} bytes", payload.len()),
                });
            }
        }
        PacketId::EventAdd => decode_adds(payload, &mut frame.actors_added)?,
        PacketId::EventDel => fixed(payload, 4, &mut frame.actors_deleted, |c| c.u32())?,
        PacketId::EventParent => fixed(payload, 8, &mut frame.parenting, |c| {
            Some(Parenting {
                actor_id: c.u32()?,
                parent_id: c.u32()?,
            })
        })?,
        PacketId::Collision => fixed(payload, 14, &mut frame.collisions, |c| {
            Some(Collision {
                collision_id: c.u32()?,
                actor1: c.u32()?,
                actor2: c.u32()?,
                actor1_is_hero: c.bool()?,
                actor2_is_hero: c.bool()?,
            })
        })?,
        PacketId::Position => fixed(payload, 28, &mut frame.positions, |c| {
            Some(Position {
                actor_id: c.u32()?,
                location_m: Vec3::from_cm(c.vec3()?),
                rotation: Rotation::from_euler(c.vec3()?),
            })
        })?,
        PacketId::State => fixed(payload, 10, &mut frame.traffic_lights, |c| {
            Some(TrafficLightState {
                actor_id: c.u32()?,
                frozen: c.bool()?,
                elapsed_s: c.f32()?,
                color: LightColor::from_u8(c.u8()?),
            })
        })?,
        PacketId::AnimVehicle => fixed(payload, 21, &mut frame.vehicle_controls, |c| {
            Some(VehicleControl {
                actor_id: c.u32()?,
                steer: c.f32()?,
                throttle: c.f32()?,
                brake: c.f32()?,
                hand_brake: c.bool()?,
                gear: c.i32()?,
            })
        })?,
        PacketId::AnimWalker => fixed(payload, 8, &mut frame.walker_animations, |c| {
            Some(WalkerAnimation {
                actor_id: c.u32()?,
                speed_mps: c.f32()? / 100.0,
            })
        })?,
        PacketId::VehicleLight => fixed(payload, 8, &mut frame.vehicle_lights, |c| {
            Some(VehicleLight {
                actor_id: c.u32()?,
                lights: VehicleLightFlags(c.u32()?),
            })
        })?,
        PacketId::SceneLight => fixed(payload, 26, &mut frame.scene_lights, |c| {
            Some(SceneLight {
                light_id: c.i32()?,
                intensity: c.f32()?,
                color: [c.f32()?, c.f32()?, c.f32()?, c.f32()?],
                on: c.bool()?,
                light_group: c.u8()?,
            })
        })?,
        PacketId::Kinematics => fixed(payload, 28, &mut frame.kinematics, |c| {
            Some(Kinematics {
                actor_id: c.u32()?,
                velocity_mps: Vec3::raw(c.vec3()?),
                angular_velocity_dps: Vec3::raw(c.vec3()?),
            })
        })?,
        PacketId::BoundingBox => fixed(payload, 28, &mut frame.bounding_boxes, bbox)?,
        PacketId::TriggerVolume => fixed(payload, 28, &mut frame.trigger_volumes, bbox)?,
        PacketId::PlatformTime => frame.platform_time_s = Some(single_f64(payload)?),
        PacketId::VisualTime => frame.visual_time_s = Some(single_f64(payload)?),
        PacketId::FrameCounter => {
            if payload.len() != 8 {
                return Err(Bad {
                    at: 0,
                    detail: format!("expected 8 bytes, packet has {}", payload.len()),
                });
            }
            frame.frame_counter = Cursor::new(payload).u64();
        }
        PacketId::TrafficLightTime => fixed(payload, 16, &mut frame.traffic_light_times, |c| {
            Some(TrafficLightTime {
                actor_id: c.u32()?,
                green_s: c.f32()?,
                yellow_s: c.f32()?,
                red_s: c.f32()?,
            })
        })?,
        PacketId::VehicleDoor => fixed(payload, 6, &mut frame.vehicle_doors, |c| {
            Some(VehicleDoor {
                actor_id: c.u32()?,
                door: c.u8()?,
                open: c.bool()?,
            })
        })?,
        PacketId::AnimBiker => fixed(payload, 12, &mut frame.biker_animations, |c| {
            Some(BikerAnimation {
                actor_id: c.u32()?,
                forward_speed: c.f32()?,
                engine_rotation: c.f32()?,
            })
        })?,
        // The wheel layout changed between releases; try the known ones. A layout this reader
        // does not know leaves the packet skipped rather than failing the file.
        PacketId::PhysicsControl => {
            for stride in [48, 36] {
                let before = frame.physics_controls.len();
                if decode_physics(payload, stride, &mut frame.physics_controls).is_some() {
                    return Ok(true);
                }
                frame.physics_controls.truncate(before);
            }
            return Ok(false);
        }
        PacketId::WalkerBones | PacketId::AnimVehicleWheels => return Ok(false),
    }
    Ok(true)
}

fn decode_adds(payload: &[u8], out: &mut Vec<ActorAdd>) -> Result<(), Bad> {
    let mut c = Cursor::new(payload);
    let n = c.u16().ok_or_else(|| short(&c, "the record count"))?;
    for _ in 0..n {
        let start = c.pos();
        let bad_utf8 = |what: &str| Bad {
            at: start,
            detail: format!("{what} is not UTF-8"),
        };
        let actor_id = c.u32().ok_or_else(|| short(&c, "an actor"))?;
        let kind = ActorKind::from_u8(c.u8().ok_or_else(|| short(&c, "an actor"))?);
        let location = c.vec3().ok_or_else(|| short(&c, "an actor"))?;
        let rotation = c.vec3().ok_or_else(|| short(&c, "an actor"))?;
        let blueprint_uid = c.u32().ok_or_else(|| short(&c, "an actor"))?;
        let blueprint = c
            .string()
            .ok_or_else(|| short(&c, "a blueprint id"))?
            .map_err(|_| bad_utf8("blueprint id"))?;
        let n_attr = c.u16().ok_or_else(|| short(&c, "an attribute count"))?;
        // Each attribute takes at least 5 bytes: cap the reservation by what is left.
        let mut attributes = Vec::with_capacity((n_attr as usize).min(c.remaining() / 5));
        for _ in 0..n_attr {
            let kind = c.u8().ok_or_else(|| short(&c, "an attribute"))?;
            let id = c
                .string()
                .ok_or_else(|| short(&c, "an attribute"))?
                .map_err(|_| bad_utf8("attribute id"))?;
            let value = c
                .string()
                .ok_or_else(|| short(&c, "an attribute"))?
                .map_err(|_| bad_utf8("attribute value"))?;
            attributes.push(Attribute { kind, id, value });
        }
        out.push(ActorAdd {
            actor_id,
            kind,
            location_m: Vec3::from_cm(location),
            rotation: Rotation::from_euler(rotation),
            blueprint_uid,
            blueprint,
            attributes,
        });
    }
    if c.remaining() != 0 {
        return Err(Bad {
            at: c.pos(),
            detail: format!("{} bytes left after {n} actors", c.remaining()),
        });
    }
    Ok(())
}

/// One physics-control packet with wheel records of `stride` bytes; `None` if it does not fit.
fn decode_physics(payload: &[u8], stride: usize, out: &mut Vec<PhysicsControl>) -> Option<()> {
    let mut c = Cursor::new(payload);
    let n = c.u16()?;
    for _ in 0..n {
        let actor_id = c.u32()?;
        let max_rpm = c.f32()?;
        c.bytes(4 * 4)?; // moi, three damping rates
        c.bool()?; // gear autobox
        c.bytes(4 * 2)?; // clutch strength, final ratio
        let mass_kg = c.f32()?;
        let drag_coefficient = c.f32()?;
        let com = c.vec3()?;
        let torque_points = c.u32()? as usize;
        c.bytes(torque_points.checked_mul(8)?)?;
        let forward_gears = c.u32()?;
        c.bytes((forward_gears as usize).checked_mul(12)?)?;
        let steer_points = c.u32()? as usize;
        c.bytes(steer_points.checked_mul(8)?)?;
        let wheels = c.u32()?;
        c.bytes((wheels as usize).checked_mul(stride)?)?;
        out.push(PhysicsControl {
            actor_id,
            max_rpm,
            mass_kg,
            drag_coefficient,
            // The physics API gives the centre of mass in metres already.
            center_of_mass_m: Vec3::raw(com),
            forward_gears,
            wheels,
            wheel_record_bytes: stride as u32,
        });
    }
    (c.remaining() == 0).then_some(())
}
