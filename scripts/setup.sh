#!/usr/bin/env bash
# One-command set-up on a fresh Debian machine (idempotent):
#   Debian packages that are missing, the Python environment in .venv from the
#   pinned lock, the package itself; then the main job on a bundled part.
#   ./scripts/setup.sh            set up, then run `feeder-opt design models/rectangle-2x1.json`
#   ./scripts/setup.sh --no-run   set up only (CI)
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
# Debian packages the project needs beyond python3: HarfBuzz's subsetter and a font for WeasyPrint
# (PDF reports), poppler-utils (the tests rasterise a PDF page), chromium (the tests open a report
# in a real headless browser), gcc (compiles the search kernel once, feeder_opt/search/kernel.py).
APT_PACKAGES=(libharfbuzz-subset0 fonts-dejavu-core poppler-utils chromium gcc)

missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ! "$PY" -m venv --help >/dev/null 2>&1; then missing+=(python3-venv); fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

stamp=.venv/.feeder-opt-lock
want=$(cat requirements-lock.txt pyproject.toml | sha256sum | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: building .venv from requirements-lock.txt" >&2
  [ -x .venv/bin/python ] || "$PY" -m venv .venv
  .venv/bin/python -m pip install -q --disable-pip-version-check --upgrade pip 2>/dev/null || true
  .venv/bin/python -m pip install -q --disable-pip-version-check -r requirements-lock.txt
  .venv/bin/python -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e .
  echo "$want" > "$stamp"
else
  echo "setup: .venv is up to date" >&2
fi

if [ "${1:-}" != "--no-run" ]; then
  echo "setup: running the main job: feeder-opt design models/rectangle-2x1.json" >&2
  .venv/bin/feeder-opt design models/rectangle-2x1.json
fi
