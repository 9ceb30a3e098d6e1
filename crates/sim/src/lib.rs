//! priboot-sim: the closed-loop simulator (work in progress).
