#!/usr/bin/env python3
"""Render ribbonfab's SVG files with a real renderer (rsvg-convert) and check the PNG's
size in pixels: a sheet of S mm at DPI dots per inch must be round(S / 25.4 * DPI) pixels
square (rsvg may round up by one). Usage: check_svg.py DPI FILE.svg..."""
import re
import struct
import subprocess
import sys

dpi = float(sys.argv[1])
failed = False
bad = 0
for path in sys.argv[2:]:
    text = open(path, encoding="utf-8").read()
    width_mm = float(re.search(r'width="([0-9.]+)mm"', text).group(1))
    height_mm = float(re.search(r'height="([0-9.]+)mm"', text).group(1))
    png = path + ".png"
    subprocess.run(["rsvg-convert", "--dpi-x", str(dpi), "--dpi-y", str(dpi),
                    "-b", "white", "-o", png, path], check=True)
    with open(png, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n":
        print(f"FAIL {path}: not a PNG")
        failed = True
        bad += 1
        continue
    w_px, h_px = struct.unpack(">II", head[16:24])
    want = (width_mm / 25.4 * dpi, height_mm / 25.4 * dpi)
    ok = all(abs(got - w) <= 1.0 for got, w in zip((w_px, h_px), want))
    print(f"{'ok' if ok else 'FAIL'} {path}: {width_mm} x {height_mm} mm -> "
          f"{w_px} x {h_px} px at {dpi:g} dpi (want {want[0]:.1f} x {want[1]:.1f})")
    failed = failed or not ok
    bad += not ok
print(f"check_svg: {len(sys.argv) - 2 - bad} passed, {bad} failed")
sys.exit(1 if failed else 0)
