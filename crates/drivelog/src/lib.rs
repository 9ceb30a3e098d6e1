//! priboot's driving-log format. IN PROGRESS.
