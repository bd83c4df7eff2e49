"""python3 -m radsim study STUDY.json ...: what `radsim study` runs.
python3 -m radsim ifc MODEL.ifc OUT_DIR ...: radsim.ifc.convert from the shell."""
import argparse
import sys

from . import InputError, study

USAGE = ("usage: python3 -m radsim study STUDY.json [--out DIR] [--scheduler ADDRESS] "
         "[--workers N]\n"
         "       python3 -m radsim ifc MODEL.ifc OUT_DIR [--workplane-height M] [--border M] "
         "[--spacing M] [--no-glass]")


def ifc_main(argv):
    p = argparse.ArgumentParser(prog="python3 -m radsim ifc",
                                description="An IFC model as a radsim scene (radsim.ifc.convert).")
    p.add_argument("model")
    p.add_argument("out_dir")
    p.add_argument("--workplane-height", type=float, default=0.8)
    p.add_argument("--border", type=float, default=0.5)
    p.add_argument("--spacing", type=float, default=None)
    p.add_argument("--no-glass", action="store_true")
    a = p.parse_args(argv)
    try:
        from . import ifc
    except ImportError as e:
        print(f"radsim: {e}", file=sys.stderr)
        return 1
    try:
        scene = ifc.convert(a.model, a.out_dir, glass=not a.no_glass,
                            workplane_height=a.workplane_height, border=a.border,
                            spacing=a.spacing)
    except InputError as e:
        print(f"radsim: {e}", file=sys.stderr)
        return 2
    s = scene.ifc_stats
    print(f"{a.out_dir}/scene.json: {s['triangles']} triangles, {s['area_m2']:.1f} m², "
          f"{s['spaces']} spaces, {s['sensor_sets']} sensor sets; no light sources yet "
          "(add luminaires; spaces.json has each space's centre)")
    return 0


if __name__ == "__main__":
    if len(sys.argv) >= 2 and sys.argv[1] == "study":
        sys.exit(study.main(sys.argv[2:]))
    if len(sys.argv) >= 2 and sys.argv[1] == "ifc":
        sys.exit(ifc_main(sys.argv[2:]))
    print(USAGE, file=sys.stderr)
    sys.exit(2)
