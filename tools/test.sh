#!/usr/bin/env bash
# The whole test suite: C++ unit tests (CTest), then the Python tests (pytest), which include the
# hardware co-simulation, synthesis-flow, wheel and hostile-input suites.
# Exits non-zero on any failure. Run tools/setup.sh first.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
[ -x "$PY" ] || { echo "test: .venv missing, run tools/setup.sh first" >&2; exit 2; }
JOBS="${JOBS:-$(nproc)}"

echo "== C++ unit tests (CTest)"
cmake -S . -B build/tests -G Ninja -DTRISECT_TESTS=ON -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/tests -j "$JOBS"
ctest --test-dir build/tests --output-on-failure -j "$JOBS"

echo "== Python tests (pytest)"
set +e
# own temp dir: pytest prunes old /tmp/pytest-of-USER dirs, which breaks concurrent runs
"$PY" -m pytest -q --basetemp "$PWD/build/pytest-tmp" tests
rc=$?
set -e
# pytest exit 5 = no tests collected: that means a broken suite, not a pass
if [ "$rc" -eq 5 ]; then echo "test: pytest collected no tests" >&2; exit 1; fi
[ "$rc" -eq 0 ] || exit "$rc"
echo "== all tests passed"
