//! Truncated, corrupted and changed logs through the dataset.
mod common;

use priboot_dataset::{Dataset, Loader, LoaderConfig, OpenOptions};

fn keep() -> OpenOptions {
    OpenOptions {
        keep_damaged: true,
        ..OpenOptions::default()
    }
}

#[test]
fn a_truncated_log_names_file_and_frame_and_keeps_its_earlier_frames() {
    let dir = common::temp_dir("truncated");
    let path = common::write_log(&dir, "5", 200, 0.7);
    let bytes = std::fs::read(&path).unwrap();
    // Cut inside the payload of a middle block.
    let full = Dataset::open(&path).unwrap();
    let b = full.logs()[0].blocks[6];
    std::fs::write(&path, &bytes[..b.offset as usize + 40]).unwrap();

    let e = Dataset::open(&dir).unwrap_err().to_string();
    assert!(e.contains("route_5.pdl"), "{e}");
    assert!(e.contains("block #6 (from frame #120)"), "{e}");

    let ds = Dataset::open_with(&[&dir], &keep()).unwrap();
    let log = &ds.logs()[0];
    assert_eq!(log.frames.len(), 120, "blocks 0-5 read back");
    assert!(log.damage.as_deref().unwrap().contains("frame #120"));
    assert_eq!(log.samples.len(), 80);
    assert_eq!(log.frames, full.logs()[0].frames[..120]);
    // The intact part is usable.
    let loader = Loader::new(&ds, &mut common::maps(), LoaderConfig::validation(40)).unwrap();
    let n: usize = loader.epoch(0).map(|b| b.unwrap().len).sum();
    assert_eq!(n, 80);
}

#[test]
fn a_corrupted_block_names_file_and_frame() {
    let dir = common::temp_dir("corrupted");
    let path = common::write_log(&dir, "6", 200, 1.1);
    let full = Dataset::open(&path).unwrap();
    let b = full.logs()[0].blocks[4];
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[b.offset as usize + 40] ^= 0x5a;
    std::fs::write(&path, &bytes).unwrap();

    let e = Dataset::open(&path).unwrap_err().to_string();
    assert!(
        e.contains("route_6.pdl") && e.contains("from frame #80"),
        "{e}"
    );
    assert!(e.contains("checksum"), "{e}");
    let ds = Dataset::open_with(&[&path], &keep()).unwrap();
    assert_eq!(ds.logs()[0].frames.len(), 80);
    assert_eq!(ds.stats().damaged, 1);
}

#[test]
fn a_log_changed_after_opening_is_an_error_not_wrong_samples() {
    let dir = common::temp_dir("changed");
    let path = common::write_log(&dir, "8", 100, 0.2);
    let ds = Dataset::open(&dir).unwrap();
    let loader = Loader::new(&ds, &mut common::maps(), LoaderConfig::validation(60)).unwrap();
    // Another log under the same name: frames elsewhere.
    common::write_log(&dir, "8", 100, 2.0);
    let first = loader.epoch(0).next().unwrap();
    let e = first.unwrap_err().to_string();
    assert!(
        e.contains("route_8.pdl") && e.contains("changed since it was opened"),
        "{e}"
    );
    assert!(e.contains("frame #"), "{e}");
    let _ = path;
}
