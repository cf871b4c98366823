#!/usr/bin/env bash
# One-time setup on Debian 12: system packages, a virtual environment in .venv and the
# project installed into it (editable, with test extras). Safe to re-run.
set -euo pipefail
cd "$(dirname "$0")/.."

# Build tools, GoogleTest for the C++ tests, Verilator/Yosys/OpenSTA for the hardware flow,
# Embree for the cross-checks.
APT_PACKAGES=(build-essential g++ cmake ninja-build git python3 python3-venv python3-dev
              libgtest-dev verilator yosys opensta libembree-dev)
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install --upgrade pip
# editable: the C++ extension is built by scikit-build-core into build/ and Python files are
# used from src/ directly
.venv/bin/python -m pip install -e ".[test,synth,cluster]"
echo "setup: done. Try: .venv/bin/trisect render -o default.png"
