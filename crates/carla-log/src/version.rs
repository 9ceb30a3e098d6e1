//! Which CARLA release a file looks like. The header's version field is 1 in every release, so
//! the guess comes from what the file contains: the packet ids used (later releases appended
//! ids) and the layout of the wheel records in physics-control packets.

use crate::frame::Frame;
use crate::packet::{packet_label, PacketId};

/// Releases this reader knows, oldest first.
pub const KNOWN_RELEASES: [&str; 6] = ["0.9.10", "0.9.11", "0.9.12", "0.9.13", "0.9.14", "0.9.15"];

/// Collects evidence frame by frame; [`VersionEvidence::guess`] gives the range.
#[derive(Debug, Clone)]
pub struct VersionEvidence {
    seen: [bool; 256],
    wheel_record_bytes: Option<u32>,
    frames: u64,
}

/// A range of releases consistent with the file, with the reasons.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VersionGuess {
    pub earliest: &'static str,
    /// `None`: nothing in the file rules out releases after `earliest`.
    pub latest: Option<&'static str>,
    pub reasons: Vec<String>,
}

impl VersionGuess {
    /// e.g. `0.9.10`, `0.9.11–0.9.13`, `0.9.15 or later`.
    pub fn range(&self) -> String {
        match self.latest {
            Some(l) if l == self.earliest => l.to_owned(),
            Some(l) => format!("{}–{}", self.earliest, l),
            None => format!("{} or later", self.earliest),
        }
    }
}

impl Default for VersionEvidence {
    fn default() -> Self {
        VersionEvidence {
            seen: [false; 256],
            wheel_record_bytes: None,
            frames: 0,
        }
    }
}

impl VersionEvidence {
    pub fn observe(&mut self, frame: &Frame) {
        self.frames += 1;
        for (id, _) in frame.packet_counts.ids() {
            self.seen[id as usize] = true;
        }
        if let Some(p) = frame.physics_controls.first() {
            self.wheel_record_bytes.get_or_insert(p.wheel_record_bytes);
        }
    }

    pub fn guess(&self) -> VersionGuess {
        let idx = |v: &str| KNOWN_RELEASES.iter().position(|r| *r == v).unwrap_or(0);
        let mut lo = 0usize;
        let mut hi: Option<usize> = None;
        let mut reasons = Vec::new();
        let max_id = (0..256).rev().find(|&i| self.seen[i]).map(|i| i as u8);
        if let Some(max_id) = max_id {
            match PacketId::from_u8(max_id) {
                Some(p) if p as u8 >= 18 => {
                    lo = lo.max(idx(p.since()));
                    reasons.push(format!(
                        "uses packet id {}, written since {}",
                        packet_label(max_id),
                        p.since()
                    ));
                }
                Some(_) => {
                    // 0.9.15's recorder writes visual time (20) every frame and wheel
                    // animation (22) for every vehicle.
                    if self.frames > 0 {
                        hi = Some(idx("0.9.14"));
                        reasons.push(
                            "no packet id above 17 (0.9.15 writes ids 20 and 22 every frame)"
                                .into(),
                        );
                    }
                }
                None => {
                    lo = KNOWN_RELEASES.len() - 1;
                    reasons.push(format!(
                        "uses packet id {max_id}, unknown to 0.9.15: a newer release"
                    ));
                }
            }
        }
        match self.wheel_record_bytes {
            Some(36) => {
                hi = Some(0);
                reasons
                    .push("physics wheels of 36 bytes (0.9.10 layout, no tyre stiffness)".into());
            }
            Some(48) => {
                lo = lo.max(1);
                reasons.push(
                    "physics wheels of 48 bytes (tyre stiffness fields, after 0.9.10)".into(),
                );
            }
            _ => {}
        }
        if let Some(h) = hi {
            if h < lo {
                reasons.push("evidence conflicts; range shows the lower bound".into());
                hi = Some(lo);
            }
        }
        VersionGuess {
            earliest: KNOWN_RELEASES.get(lo).copied().unwrap_or("0.9.10"),
            latest: hi.and_then(|h| KNOWN_RELEASES.get(h).copied()),
            reasons,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame_with(ids: &[u8], wheel_bytes: Option<u32>) -> Frame {
        let mut f = Frame::default();
        for &id in ids {
            f.packet_counts.bump(id);
        }
        if let Some(b) = wheel_bytes {
            f.physics_controls.push(crate::types::PhysicsControl {
                actor_id: 1,
                max_rpm: 0.0,
                mass_kg: 0.0,
                drag_coefficient: 0.0,
                center_of_mass_m: Default::default(),
                forward_gears: 0,
                wheels: 4,
                wheel_record_bytes: b,
            });
        }
        f
    }

    fn guess(ids: &[u8], wheels: Option<u32>) -> String {
        let mut e = VersionEvidence::default();
        e.observe(&frame_with(ids, wheels));
        e.guess().range()
    }

    #[test]
    fn ranges_from_ids_and_wheel_layout() {
        assert_eq!(guess(&[0, 1, 6, 15], Some(36)), "0.9.10");
        assert_eq!(guess(&[0, 1, 6, 15], Some(48)), "0.9.11–0.9.14");
        assert_eq!(guess(&[0, 1, 6], None), "0.9.10–0.9.14");
        assert_eq!(guess(&[0, 1, 20, 21], Some(48)), "0.9.14 or later");
        assert_eq!(guess(&[0, 1, 20, 22], None), "0.9.15 or later");
        assert_eq!(guess(&[0, 1, 77], None), "0.9.15 or later");
        // Conflicting evidence keeps the lower bound from the ids.
        assert_eq!(guess(&[0, 1, 22], Some(36)), "0.9.15");
    }
}
