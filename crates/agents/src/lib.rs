//! priboot-agents: agents for the simulator (work in progress).
