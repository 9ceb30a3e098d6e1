//! The network input's bits stay what they were: on the BEV bench's 100-actor Town10HD
//! scene (the 50 frames of `cargo bench -p priboot-bev -- direct`), the streamed drawing
//! (the loader's) equals compositing in place, and the frames' checksum is the one every
//! version since 5b1c40c printed; the mask tensors' checksum is 16347dd's. Speed work on
//! the direct path must keep these.

use priboot_bev::{demo, BevConfig, BevRenderer, Preset, NET};
use priboot_map::Map;
use priboot_snapshot::WorldSnapshot;

const MAP: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/maps/Town10HD.xodr"
);

/// FNV-1a over the bits of the 50 frames' inputs, as the bench prints it (commits 5b1c40c,
/// dfa9857 and 16347dd all printed this value on the project's x86-64 VM).
const CHECKSUM: u64 = 0x21cf_d8c2_20de_b162;

/// The bench's frames: the ego along its lane before a junction, 100 actors, the route ahead.
fn bench_frames(map: &Map) -> Vec<WorldSnapshot> {
    let ego = demo::junction_approaches(map)[3];
    let base = demo::scene(map, &ego, 100);
    let route = demo::follow_lane(map, &ego, 60);
    (0..50.min(route.len() - 1))
        .map(|k| {
            let mut s = base.clone();
            let (a, b) = (route[k], route[k + 1]);
            s.ego.pose.location = a;
            s.ego.pose.yaw_deg = (b.y - a.y).atan2(b.x - a.x).to_degrees();
            s.route = route[k..].to_vec();
            s
        })
        .collect()
}

fn bits(x: &[f32]) -> Vec<u32> {
    x.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn network_input_bits_are_unchanged_on_the_100_actor_scene() {
    let map = Map::from_file(MAP).expect("Town10HD from ../shared/data");
    let frames = bench_frames(&map);
    assert_eq!(frames.len(), 50);
    let mut bev = BevRenderer::new(&map, BevConfig::new(Preset::Faithful));
    let n = 3 * NET * NET;
    // Output slots as the loader's batch gives them: dirty, and misaligned for one frame.
    let mut slots = vec![f32::NAN; 2 * n + 1];
    let mut plain = vec![0f32; n];
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for (k, s) in frames.iter().enumerate() {
        let at = if k % 2 == 0 { 0 } else { n + 1 };
        let out = &mut slots[at..at + n];
        bev.render_network_input_streamed_into(s, out);
        bev.render_network_input_into(s, &mut plain);
        assert!(bits(out) == bits(&plain), "frame {k}: streamed != in place");
        for v in out.iter() {
            for byte in v.to_bits().to_le_bytes() {
                h = (h ^ byte as u64).wrapping_mul(0x100_0000_01b3);
            }
        }
    }
    assert_eq!(h, CHECKSUM, "checksum of the 50 inputs: {h:016x}");
}

#[test]
fn shifted_and_turned_egos_draw_the_same_bits_both_ways() {
    let map = Map::from_file(MAP).expect("Town10HD from ../shared/data");
    let frames = bench_frames(&map);
    let n = 3 * NET * NET;
    let mut out = vec![0f32; n];
    let mut plain = vec![0f32; n];
    for preset in [Preset::Faithful, Preset::Priboot] {
        let mut bev = BevRenderer::new(&map, BevConfig::new(preset));
        for (k, s) in frames.iter().enumerate().step_by(7) {
            // As the loader's augmentation: up to +-10 degrees, +-1 m sideways.
            let mut s = s.clone();
            s.ego.pose.yaw_deg += -10.0 + 3.3 * (k % 7) as f64;
            s.ego.pose.location.x += 0.13 * k as f64 - 1.0;
            bev.render_network_input_streamed_into(&s, &mut out);
            bev.render_network_input_into(&s, &mut plain);
            assert!(bits(&out) == bits(&plain), "{preset:?} frame {k}");
        }
    }
}

/// FNV-1a over the bits of the 50 frames' 14x224x224 mask tensors (every 5th frame), as
/// commit 16347dd draws them.
const MASK_CHECKSUM: u64 = 0xb05d_b7d2_98eb_5612;

#[test]
fn mask_tensor_bits_are_unchanged_on_the_100_actor_scene() {
    let map = Map::from_file(MAP).expect("Town10HD from ../shared/data");
    let frames = bench_frames(&map);
    let mut bev = BevRenderer::new(&map, BevConfig::new(Preset::Faithful));
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut into = vec![f32::NAN; 14 * NET * NET];
    for s in frames.iter().step_by(5) {
        let m = bev.render_mask_tensor(s);
        // The loader's path: into a used buffer, without the RGB view.
        bev.render_mask_tensor_into(s, &mut into);
        assert!(bits(&m) == bits(&into), "render_mask_tensor_into differs");
        for v in &m {
            for byte in v.to_bits().to_le_bytes() {
                h = (h ^ byte as u64).wrapping_mul(0x100_0000_01b3);
            }
        }
    }
    assert_eq!(h, MASK_CHECKSUM, "checksum of the mask tensors: {h:016x}");
}
