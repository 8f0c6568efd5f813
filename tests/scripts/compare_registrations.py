"""Compares two registration output folders (registration_outputs.h) and prints the largest
differences.

  compare_registrations.py A B              every output file byte for byte, report.json
                                            without its times; exit 1 on any difference
  compare_registrations.py A B --within T   the meshes' vertices, the correspondences' and
                                            error.ply's distances, params.json's numbers and
                                            report.json's distances within T (metres for
                                            scans in metres); faces and statuses equal
"""
import json
import math
import pathlib
import re
import struct
import sys

MESHES = ["registered.ply", "fitted.ply", "error.ply"]
FILES = MESHES + ["params.json", "correspondences.txt"]
PLY_TYPES = {"char": "b", "uchar": "B", "short": "h", "ushort": "H", "int": "i", "uint": "I",
             "float": "f", "double": "d", "int8": "b", "uint8": "B", "int32": "i", "float32": "f"}


def read_ply(path):
    """Vertex properties (name -> list of values) and the faces (list of tuples)."""
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().splitlines()
    if "format binary_little_endian 1.0" not in header:
        raise SystemExit(f"{path}: only binary little-endian PLY is compared")
    elements, current = [], None
    for line in header:
        words = line.split()
        if words[0] == "element":
            current = {"name": words[1], "count": int(words[2]), "properties": []}
            elements.append(current)
        elif words[0] == "property":
            current["properties"].append(words[1:])
    offset, vertices, faces = end, {}, []
    for element in elements:
        for _ in range(element["count"]):
            row = []
            for prop in element["properties"]:
                if prop[0] == "list":
                    (n,) = struct.unpack_from("<" + PLY_TYPES[prop[1]], data, offset)
                    offset += struct.calcsize(PLY_TYPES[prop[1]])
                    fmt = "<%d%s" % (n, PLY_TYPES[prop[2]])
                    row.append(struct.unpack_from(fmt, data, offset))
                    offset += struct.calcsize(fmt)
                else:
                    fmt = "<" + PLY_TYPES[prop[0]]
                    row.append(struct.unpack_from(fmt, data, offset)[0])
                    offset += struct.calcsize(fmt)
            if element["name"] == "vertex":
                for prop, value in zip(element["properties"], row):
                    vertices.setdefault(prop[-1], []).append(value)
            elif element["name"] == "face":
                faces.append(row[0])
    return vertices, faces


def numbers(value, prefix=""):
    """Every number of a JSON value, by path."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return {}
    if isinstance(value, (int, float)):
        return {prefix: float(value)}
    items = value.items() if isinstance(value, dict) else enumerate(value)
    found = {}
    for key, item in items:
        found.update(numbers(item, f"{prefix}/{key}"))
    return found


def without_times(report):
    """report.json without what depends on the clock: every "seconds" value, and durations
    ("0.10 s") inside the stages' texts."""
    if isinstance(report, dict):
        return {k: without_times(v) for k, v in report.items() if k != "seconds"}
    if isinstance(report, list):
        return [without_times(v) for v in report]
    if isinstance(report, str):
        return re.sub(r"\b\d+(\.\d+)? s\b", "<time> s", report)
    return report


def max_difference(a, b, what):
    if len(a) != len(b):
        raise SystemExit(f"{what}: {len(a)} values against {len(b)}")
    return max((abs(x - y) for x, y in zip(a, b)), default=0.0)


def compare_within(a, b, tolerance):
    worst = {}
    for name in MESHES:
        va, fa = read_ply(a / name)
        vb, fb = read_ply(b / name)
        if fa != fb:
            raise SystemExit(f"{name}: the faces differ")
        for prop in ("x", "y", "z", "distance"):
            if prop in va:
                worst[f"{name} {prop}"] = max_difference(va[prop], vb[prop], f"{name} {prop}")
    distances = []
    for folder in (a, b):
        lines = [l for l in (folder / "correspondences.txt").read_text().splitlines() if not l.startswith("#")]
        distances.append([float(l.split()[5]) for l in lines])
    worst["correspondences.txt distance"] = max_difference(*distances, "correspondences.txt")
    pa, pb = (numbers(json.loads((f / "params.json").read_text())) for f in (a, b))
    if pa.keys() != pb.keys():
        raise SystemExit("params.json: different keys")
    worst["params.json"] = max(abs(pa[k] - pb[k]) for k in pa)
    ra, rb = (json.loads((f / "report.json").read_text()) for f in (a, b))
    if ra["status"] != rb["status"]:
        raise SystemExit(f"report.json: status {ra['status']} against {rb['status']}")
    ea, eb = numbers(ra["errors"]), numbers(rb["errors"])
    worst["report.json errors"] = max(abs(ea[k] - eb[k]) for k in ea)
    for what, value in worst.items():
        print(f"{what}: max difference {value:.3g}")
    largest = max(worst.values())
    print(f"largest difference {largest:.3g} (tolerance {tolerance:g})")
    return largest <= tolerance


def compare_exact(a, b):
    same = True
    for name in FILES + ["preview.png"]:
        if (a / name).exists() != (b / name).exists():
            print(f"{name}: in only one of the folders")
            same = False
        elif (a / name).exists() and (a / name).read_bytes() != (b / name).read_bytes():
            print(f"{name}: differs")
            same = False
    ra, rb = (without_times(json.loads((f / "report.json").read_text())) for f in (a, b))
    if ra != rb:
        print("report.json: differs beyond its times")
        same = False
    return same


def main():
    a, b = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    if len(sys.argv) == 5 and sys.argv[3] == "--within":
        ok = compare_within(a, b, float(sys.argv[4]))
    elif len(sys.argv) == 3:
        ok = compare_exact(a, b)
    else:
        raise SystemExit(__doc__)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
