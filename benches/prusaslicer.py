#!/usr/bin/env python3
"""The reference for `cargo bench --bench gcode`: the bench's part (R = 60 mm, w = 10 mm,
half-ring, 0.15 + 4 x 0.05 mm) sliced by the PrusaSlicer CLI with Prusa's own MK3S presets.

    python3 benches/prusaslicer.py OUT_DIR [RUNS]

writes OUT_DIR/part.stl (the ribbon as a closed mesh), OUT_DIR/mk3s.ini (Prusa's
"Original Prusa i3 MK3S & MK3S+" printer, "0.15mm QUALITY @MK3" print and "Generic PLA"
filament presets with their inheritance resolved, from the PrusaResearch.ini that ships with
the installed PrusaSlicer, with the layer heights set to the bench's), then times RUNS
`prusa-slicer --export-gcode` runs and prints their median, min and max wall time.
"""
import math, os, statistics, struct, subprocess, sys, time

INI = "/usr/share/PrusaSlicer/profiles/PrusaResearch.ini"
R, W, OPENING_DEG, FIRST, LAYER, N_ACTIVE = 60.0, 10.0, 180.0, 0.15, 0.05, 4
PRESETS = [
    ("printer", "Original Prusa i3 MK3S & MK3S+"),
    ("print", "0.15mm QUALITY @MK3"),
    ("filament", "Generic PLA"),
]


def sections(path):
    out, cur = {}, None
    for line in open(path, encoding="utf-8"):
        line = line.rstrip("\n")
        if line.startswith("[") and line.endswith("]"):
            cur = out.setdefault(line[1:-1], {})
        elif cur is not None and " = " in line:
            k, v = line.split(" = ", 1)
            cur[k] = v
        elif cur is not None and line.endswith(" ="):
            cur[line[:-2]] = ""
    return out


def resolve(secs, kind, name):
    """A preset's keys: its parents' (in order, later ones win), then its own."""
    own = secs[f"{kind}:{name}"]
    keys = {}
    for parent in [p.strip().strip('"') for p in own.get("inherits", "").split(";") if p.strip()]:
        keys.update(resolve(secs, kind, parent))
    keys.update({k: v for k, v in own.items() if k not in ("inherits", "renamed_from")})
    return keys


def write_ini(path):
    secs = sections(INI)
    keys = {}
    for kind, name in PRESETS:
        keys.update(resolve(secs, kind, name))
    for k in ("compatible_printers", "compatible_printers_condition", "compatible_prints",
              "compatible_prints_condition", "printer_vendor", "printer_model"):
        keys.pop(k, None)
    keys["layer_height"] = str(LAYER)
    keys["first_layer_height"] = str(FIRST)
    with open(path, "w", encoding="utf-8") as f:
        for k in sorted(keys):
            f.write(f"{k} = {keys[k]}\n")


def write_stl(path, segments=360):
    """Binary STL of the annular sector, thickness FIRST + N_ACTIVE x LAYER."""
    t = FIRST + N_ACTIVE * LAYER
    r0, r1 = R - W / 2, R + W / 2
    th = [math.radians(OPENING_DEG) * i / segments for i in range(segments + 1)]
    cx, cy = 125.0, 105.0 - R / 2
    def p(r, a, z):
        return (cx + r * math.cos(a), cy + r * math.sin(a), z)
    tris = []
    def quad(a, b, c, d):
        tris.extend([(a, b, c), (a, c, d)])
    for i in range(segments):
        a0, a1 = th[i], th[i + 1]
        quad(p(r0, a0, 0), p(r0, a1, 0), p(r1, a1, 0), p(r1, a0, 0))
        quad(p(r0, a0, t), p(r1, a0, t), p(r1, a1, t), p(r0, a1, t))
        quad(p(r1, a0, 0), p(r1, a1, 0), p(r1, a1, t), p(r1, a0, t))
        quad(p(r0, a1, 0), p(r0, a0, 0), p(r0, a0, t), p(r0, a1, t))
    for a, flip in ((th[0], False), (th[-1], True)):
        q = [p(r0, a, 0), p(r1, a, 0), p(r1, a, t), p(r0, a, t)]
        quad(*(q[::-1] if flip else q))
    with open(path, "wb") as f:
        f.write(b"ribbonfab bench part".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for tri in tris:
            f.write(struct.pack("<3f", 0, 0, 0))
            for v in tri:
                f.write(struct.pack("<3f", *v))
            f.write(b"\0\0")


def main():
    out = sys.argv[1]
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    os.makedirs(out, exist_ok=True)
    stl, ini, gcode = (os.path.join(out, n) for n in ("part.stl", "mk3s.ini", "part.gcode"))
    write_stl(stl)
    write_ini(ini)
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(["prusa-slicer", "--export-gcode", "--load", ini, "-o", gcode, stl],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - t0)
    print(f"prusa-slicer --export-gcode, same part: median {statistics.median(times):.3f} s, "
          f"min {min(times):.3f} s, max {max(times):.3f} s over {runs} runs "
          f"({os.path.getsize(gcode)} bytes)")


if __name__ == "__main__":
    main()
