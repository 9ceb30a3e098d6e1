//! OpenDRIVE map engine with CARLA semantics (in progress).
