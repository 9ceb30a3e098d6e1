#!/usr/bin/env bash
# Side-by-side CPU speed of the priboot-model network (Rust, tch) and PyTorch eager, same
# machine, same threads (PRIBOOT_TORCH_THREADS, default 2). Prints Rust then PyTorch, twice
# interleaved, to expose the noise of a shared VM.
set -euo pipefail
cd "$(dirname "$0")/.."
source <(scripts/setup_torch.sh --env)
export PRIBOOT_TORCH_THREADS="${PRIBOOT_TORCH_THREADS:-2}"
cargo bench -p priboot-model --bench speed --no-run >&2
echo "threads: $PRIBOOT_TORCH_THREADS, $(nproc) cores; medians"
for round in 1 2; do
  cargo bench -q -p priboot-model --bench speed 2>/dev/null
  "$PRIBOOT_TORCH_PYTHON" scripts/model_bench.py
done
