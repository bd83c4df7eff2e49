#!/usr/bin/env bash
# The command line's reuse.radsim (pipeline/reuse_file.h), measured: each scene
# solved into a directory, then with its wall reflectance 0.6 -> 0.75 into the
# same directory (reusing) and into an empty one (fresh). Prints patches,
# what was reused, report total, wall clock and peak memory, the file's size,
# and whether the two changed runs' sensors.csv are the same bytes.
#   bash bench/cli_reuse.sh [build/release/cli/radsim] [WORKDIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
R=${1:-$root/build/release/cli/radsim}
W=${2:-$(mktemp -d)}
for s in office fzk-haus; do
  rm -rf "$W/$s"; mkdir -p "$W/$s"
  for f in "$root/data/$s"/*; do ln -sf "$f" "$W/$s/"; done
  rm "$W/$s/scene.json"
  /usr/bin/python3 - "$root/data/$s/scene.json" "$W/$s" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
json.dump(d, open(f"{sys.argv[2]}/scene.json", "w"))
m = "wall" if "wall" in d["materials"] else "IfcWallStandardCase"
d["materials"][m]["reflectance"] = 0.75
json.dump(d, open(f"{sys.argv[2]}/changed.json", "w"))
PY
  for run in "scene kept" "changed kept" "changed fresh"; do
    set -- $run
    /usr/bin/time -f "%e s %M KB" "$R" solve "$W/$s/$1.json" --out "$W/$s/out-$2" --quiet \
      2> "$W/time.txt"
    /usr/bin/python3 - "$W/$s/out-$2" "$s $1 $2" "$W/time.txt" <<'PY'
import json, os, sys
r = json.load(open(f"{sys.argv[1]}/report.json")); p = f"{sys.argv[1]}/reuse.radsim"
size = f"{os.path.getsize(p) / 1e6:.1f} MB" if os.path.exists(p) else "-"
print(sys.argv[2], r["patches"], r["reused"], f"{r['timings_s']['total']:.2f} s in report,",
      " ".join(open(sys.argv[3]).read().split()[-4:]), size)
PY
  done
  cmp -s "$W/$s/out-kept/sensors.csv" "$W/$s/out-fresh/sensors.csv" \
    && echo "$s: the same sensors.csv" || echo "$s: sensors.csv DIFFERS"
done
