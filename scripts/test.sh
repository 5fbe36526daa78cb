#!/usr/bin/env bash
# The test suite on two processes. Extra arguments go to pytest.
#   ./scripts/test.sh          quick: everything except the slow cross-checks (-m "not slow")
#   ./scripts/test.sh --all    everything, the slow cross-checks included: what CI runs (.ci/run)
set -euo pipefail
cd "$(dirname "$0")/.."
select=(-m "not slow")
args=()
for a in "$@"; do
  if [[ "$a" == "--all" ]]; then select=(); else args+=("$a"); fi
done
exec .venv/bin/python -m pytest -n 2 -q ${select[@]+"${select[@]}"} ${args[@]+"${args[@]}"}
