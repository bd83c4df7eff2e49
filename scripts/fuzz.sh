#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang (ASan + UBSan) and runs each one
# for SECONDS (default 30) on its seed corpus in tests/fuzz/corpus. To fuzz for
# hours: scripts/fuzz.sh 14400 (set ASAN_OPTIONS=detect_leaks=0: CGAL's exact
# kernel keeps process-lifetime pools that LeakSanitizer reports at exit). A crash leaves crash-* files in build/fuzz/;
# turn each into a test in tests/data/bad (scene/OBJ), tests/test_meshing.cpp or, for
# fuzz_photometry (first byte even: IES, odd: EULUMDAT), tests/test_ies_reader.cpp
# or tests/test_ldt_reader.cpp.
# fuzz_export's seeds are fragments of the bundled real exports, made by
# tests/fuzz/make_export_seeds.py. HARNESSES="mesh export" runs only those.
# SEED=N fixes libFuzzer's seed (the README's test command uses 1, so that a
# run is repeatable); unset, each run explores afresh. A failure prints the
# seed and the crashing input (base64, when small) so that it can be replayed:
#   base64 -d > crash && build/fuzz/tests/fuzz/fuzz_<harness> crash
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
seed_arg=()
[ -n "${SEED:-}" ] && seed_arg=(-seed="$SEED")
missing=()
for p in clang-14 libclang-rt-14-dev; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
status=0
for f in ${HARNESSES:-scene obj mesh export photometry}; do
    work=$(mktemp -d)
    if [ "$f" = export ]; then
        python3 tests/fuzz/make_export_seeds.py "$work"
    else
        cp tests/fuzz/corpus/$f/* "$work"/ 2>/dev/null || true
    fi
    echo "fuzz_$f: ${seconds} s${SEED:+, seed $SEED}"
    rm -f build/fuzz/crash-* build/fuzz/timeout-* build/fuzz/oom-*
    if ! (cd build/fuzz && ./tests/fuzz/fuzz_$f -max_total_time="$seconds" -max_len=65536 -timeout=10 \
              -rss_limit_mb=4096 -print_final_stats=1 "${seed_arg[@]}" "$work" 2>"fuzz_$f.log"); then
        echo "fuzz_$f FAILED: see build/fuzz/fuzz_$f.log and build/fuzz/crash-*"; tail -40 "build/fuzz/fuzz_$f.log"; status=1
        grep -m1 "INFO: Seed:" "build/fuzz/fuzz_$f.log" || true
        for c in build/fuzz/crash-* build/fuzz/timeout-* build/fuzz/oom-*; do
            [ -f "$c" ] && [ "$(stat -c %s "$c")" -le 16384 ] && { echo "$c (base64):"; base64 -w 0 "$c"; echo; }
        done
    else
        grep -E "stat::number_of_executed_units|cov:" "build/fuzz/fuzz_$f.log" | tail -2
    fi
    rm -rf "$work"
done
exit $status
