#!/usr/bin/env bash
# The Python packages the driving-log example needs (msgpack, zstandard), in their own venv.
# Idempotent; the drivelog tests call it, and .ci/run may call it first to fail early.
set -euo pipefail
venv="${HOME:-/root}/.cache/priboot/venv-drivelog"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -c "import msgpack, zstandard" 2>/dev/null ||
  "$venv/bin/pip" install --quiet "msgpack==1.2.4" "zstandard==0.25.0"
echo "$venv/bin/python"
