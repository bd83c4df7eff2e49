#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite with CTest:
#   0. the sources' formatting (.clang-format, scripts/check-format.sh);
#   1. Release build, every test (under a virtual X server, so the VTK
#      screenshot tests run too);
#   2. each libFuzzer harness for a short time on its seed corpus;
#   3. the same suite built with AddressSanitizer + UndefinedBehaviorSanitizer
#      (last, so that the output closes with CTest's summary).
# `scripts/test.sh quick` runs step 1 only.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-all}
bash scripts/install-deps.sh
bash scripts/check-format.sh
# Radiance (pyradiance from PyPI) for the test of the Radiance export; without
# it (no network) those tests skip and say why; once installed, they must run.
if bash scripts/install-radiance.sh >/dev/null; then
    export RADSIM_REQUIRE_RADIANCE=1
else
    echo "test.sh: Radiance not installed; its cross-check skips" >&2
fi
# IfcOpenShell (PyPI) for radsim.ifc's tests, the same way.
if bash scripts/install-ifcopenshell.sh >/dev/null; then
    export RADSIM_REQUIRE_IFC=1
else
    echo "test.sh: IfcOpenShell not installed; radsim.ifc's tests skip" >&2
fi
# The suites run under Xvfb: the rendering tests must not skip for want of a display.
export RADSIM_REQUIRE_DISPLAY=1
run_suite() {
    bash scripts/build.sh "$1"
    xvfb-run -a -s "-screen 0 1600x1200x24" ctest --preset "$1" -j2 --timeout 1500
}
run_suite release
[ "$mode" = quick ] && exit 0
# LeakSanitizer is off: CGAL's exact kernel and TBB keep process-lifetime pools.
# A fixed seed: the same inputs each run (explore afresh with scripts/fuzz.sh alone).
ASAN_OPTIONS=detect_leaks=0 SEED="${RADSIM_FUZZ_SEED:-1}" bash scripts/fuzz.sh "${RADSIM_FUZZ_SECONDS:-30}"
ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 run_suite asan
