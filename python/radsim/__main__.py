"""python3 -m radsim study STUDY.json ...: what `radsim study` runs."""
import sys

from . import study

if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] != "study":
        print("usage: python3 -m radsim study STUDY.json [--out DIR] [--scheduler ADDRESS] "
              "[--workers N]", file=sys.stderr)
        sys.exit(2)
    sys.exit(study.main(sys.argv[2:]))
