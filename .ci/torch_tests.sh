#!/usr/bin/env bash
# The libtorch part of CI (called by .ci/run after the torch-free tests): creates/reuses the
# venv with torch==2.11.0 (tch 0.24.0's libtorch) and the reference packages, then clippy
# (warnings denied) and the tests of priboot-model and of the CLI's `torch` feature.
# The parity/ImageNet tests run the PyTorch reference (scripts/model_reference.py) and are
# required here (PRIBOOT_REQUIRE_TORCH_TESTS=1), not skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
cache="${HOME:-/root}/.cache/priboot"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$cache/target}"
export CARGO_TERM_COLOR=never
step() { printf '\n== %s (%s)\n' "$1" "$(date -u +%H:%M:%S)"; }

step "torch venv (torch==2.11.0; first run downloads ~4.6 GB)"
export PRIBOOT_TORCH_VENV="$cache/venv-torch"
source <(scripts/setup_torch.sh --env)
"$PRIBOOT_TORCH_PYTHON" -c 'import torch, torchvision; print("torch", torch.__version__, "torchvision", torchvision.__version__)'
export PRIBOOT_REQUIRE_TORCH_TESTS=1
# Small, shared machine: libtorch and the Python reference use 2 threads.
export PRIBOOT_TORCH_THREADS=2 OMP_NUM_THREADS=2

step "cargo clippy priboot-model + priboot-cli --features torch (deny warnings)"
cargo clippy -p priboot-model -p priboot-cli --features priboot-cli/torch --all-targets --locked -- -D warnings

step "cargo test priboot-model + priboot-cli --features torch"
# One test binary at a time: each parity test already runs a 2-thread PyTorch next to it.
cargo test -p priboot-model -p priboot-cli --features priboot-cli/torch --locked -- --test-threads 1

step "torch tests done"
