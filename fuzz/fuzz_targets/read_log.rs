//! Fuzz target: any bytes through the reader, the world state, the summary and the version
//! guess, with the stream length known and unknown. Must never panic or allocate unboundedly.
#![no_main]

use libfuzzer_sys::fuzz_target;
use priboot_carla_log::{Frame, LogReader, LogSummary, VersionEvidence, WorldState};

fuzz_target!(|data: &[u8]| {
    for known in [true, false] {
        let len = known.then_some(data.len() as u64);
        let Ok(mut reader) = LogReader::with_len(data, len) else {
            continue;
        };
        let mut summary = LogSummary::new(reader.header().clone());
        let mut world = WorldState::new();
        let mut evidence = VersionEvidence::default();
        let mut frame = Frame::default();
        while let Ok(true) = reader.read_frame(&mut frame) {
            world.apply(&frame);
            summary.observe(&frame);
            evidence.observe(&frame);
        }
        let _ = (evidence.guess(), summary.version(), summary.hero(), world.hero());
    }
});
