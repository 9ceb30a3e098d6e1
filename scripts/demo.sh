#!/usr/bin/env bash
# The README's main command: `priboot demo` with everything it needs set up first, so a fresh
# machine (Rust toolchain, Python 3.11 with pip) gets the whole demo, PRIBOOT included.
#
#   1. the torch venv (scripts/setup_torch.sh: torch 2.11.0 from PyPI, ~4.6 GB, a few
#      minutes the first time, reused after);
#   2. the release CLI with the torch feature (cargo; ~10-15 min cold on 2 cores);
#   3. `priboot demo` with the arguments given here (default `-o out/demo`).
#
# Where the torch venv cannot be installed (offline, no pip), it says so and runs the
# torch-free demo instead, which drives the autopilot only. PRIBOOT_DEMO_NO_TORCH=1 asks for
# the torch-free demo directly.
#
# Usage: scripts/demo.sh [priboot demo options]     e.g. scripts/demo.sh -o out/demo --no-gif
set -euo pipefail
cd "$(dirname "$0")/.."
args=("$@")
[ ${#args[@]} -gt 0 ] || args=(-o out/demo)

say() { printf 'demo.sh: %s\n' "$*" >&2; }
started=$(date +%s)

if [ -z "${PRIBOOT_DEMO_NO_TORCH:-}" ]; then
    say "setting up libtorch (scripts/setup_torch.sh)"
    if env_lines=$(scripts/setup_torch.sh --env); then
        eval "$env_lines"
        say "building the release CLI with the torch feature"
        cargo build --release -q -p priboot-cli --features torch
        say "setup took $(($(date +%s) - started)) s; running priboot demo ${args[*]}"
        exec cargo run --release -q -p priboot-cli --features torch -- demo "${args[@]}"
    fi
    say "the torch venv could not be set up (see above); running the torch-free demo," \
        "which drives the autopilot only"
fi
cargo build --release -q -p priboot-cli
say "setup took $(($(date +%s) - started)) s; running priboot demo ${args[*]}"
exec cargo run --release -q -p priboot-cli -- demo "${args[@]}"
