//! Procedural OpenDRIVE town generator: the embedded default map (in progress).
