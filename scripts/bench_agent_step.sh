#!/usr/bin/env bash
# Agent step benchmark (issue #8, docs/benchmarks.md "Agent step") in one command: builds the
# `agent_step` example and the CLI (release, torch), makes untrained lite0 / b0 / 14-channel
# lite0 checkpoints, drives Bench2Drive route 24240 (Town10HD) with each for STEPS steps
# (BEV + network + control per step, then the network alone in its before/after variants),
# and runs the PyTorch reference of the same forward. 2 intra-op threads unless
# PRIBOOT_TORCH_THREADS says otherwise.
#
# Usage: scripts/bench_agent_step.sh [STEPS (default 300)] [NET_CALLS (default 100)]
set -euo pipefail
cd "$(dirname "$0")/.."
STEPS="${1:-300}"
CALLS="${2:-100}"
source <(scripts/setup_torch.sh --env)
export PRIBOOT_TORCH_THREADS="${PRIBOOT_TORCH_THREADS:-2}"
export OMP_NUM_THREADS="$PRIBOOT_TORCH_THREADS"
TARGET="${CARGO_TARGET_DIR:-target}"
cargo build --release --locked -p priboot-cli --features torch --example agent_step --bin priboot
WORK="${PRIBOOT_BENCH_DIR:-${TMPDIR:-/tmp}/priboot-agent-step}"
mkdir -p "$WORK"
for ck in lite0 b0 lite0-masks; do
  [[ -f "$WORK/$ck/config.json" ]] && continue
  case "$ck" in
    lite0-masks) "$TARGET/release/priboot" model init --backbone lite0 --masks -o "$WORK/$ck" ;;
    *) "$TARGET/release/priboot" model init --backbone "$ck" --from-scratch -o "$WORK/$ck" ;;
  esac
done
DATA=../shared/data
echo "== machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2-), load average $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"
for ck in lite0 b0 lite0-masks; do
  echo "== agent_step $ck"
  "$TARGET/release/examples/agent_step" --checkpoint "$WORK/$ck" \
    --routes "$DATA/routes/bench2drive220.xml" --maps "$DATA/maps" --route 24240 \
    --steps "$STEPS" --threads "$PRIBOOT_TORCH_THREADS" --net-calls "$CALLS"
done
echo "== PyTorch reference"
python scripts/agent_step_torch.py "$CALLS" lite0 b0
echo "== load average at the end $(cut -d' ' -f1-3 /proc/loadavg)"
