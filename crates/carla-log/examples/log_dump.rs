//! Prints a short summary of each recorder file given: `cargo run -p priboot-carla-log
//! --example log_dump -- FILE.log...` (the full report is `priboot log info`).
use priboot_carla_log::LogSummary;

fn main() {
    for path in std::env::args().skip(1) {
        match LogSummary::read_file(&path, true, |_| {}) {
            Ok((s, damage)) => {
                let v = s.version();
                println!(
                    "{path}: map {} frames {} duration {:.3} s, looks like {} ({}), actors {}, hero {:?}, collisions {}",
                    s.header.map,
                    s.frames,
                    s.duration_s,
                    v.range(),
                    v.reasons.join("; "),
                    s.actors.len(),
                    s.hero().map(|h| (h.id, h.blueprint.as_str())),
                    s.collisions.len()
                );
                for a in s
                    .actors
                    .iter()
                    .filter(|a| a.kind == priboot_carla_log::ActorKind::Vehicle)
                {
                    println!(
                        "   {} {} {:?} spawn {} destroyed {:?} alive {} pos {} dist {:.1}",
                        a.id,
                        a.blueprint,
                        a.role_name(),
                        a.spawn_frame,
                        a.destroyed,
                        a.frames_alive,
                        a.frames_with_position,
                        a.distance_m
                    );
                }
                if let Some(e) = damage {
                    println!("  damage: {e}");
                }
            }
            Err(e) => println!("{path}: error: {e}"),
        }
    }
}
