#!/usr/bin/env python3
"""Render laser previews with a real renderer (rsvg-convert) at 800 px wide and check a
person sees something: at least MIN_INK of the pixels are not white, and some lie in each
of the sheet's four quadrants (the drawing fills the sheet, not one corner).
Usage: check_preview.py FILE-preview.svg..."""
import subprocess
import sys

from PIL import Image

MIN_INK = 0.003
bad = 0
for path in sys.argv[1:]:
    png = path + ".800.png"
    subprocess.run(["rsvg-convert", "-w", "800", "-b", "white", "-o", png, path], check=True)
    img = Image.open(png).convert("L")
    w, h = img.size
    px = img.load()
    ink = [(x, y) for y in range(h) for x in range(w) if px[x, y] < 200]
    frac = len(ink) / (w * h)
    # The sheet is the top w x w square; the title block is below it.
    quads = {(x * 2 // w, y * 2 // w) for x, y in ink if y < w}
    ok = frac >= MIN_INK and len(quads) == 4
    print(f"{'ok' if ok else 'FAIL'} {path}: {100 * frac:.2f}% ink, quadrants {sorted(quads)}")
    bad += not ok
print(f"check_preview: {len(sys.argv) - 1 - bad} passed, {bad} failed")
sys.exit(1 if bad else 0)
