#!/bin/sh
# viewer.sh FILE.gcode OUT.png [SECONDS]: open FILE in PrusaSlicer's G-code viewer on a virtual
# screen (xvfb-run), wait SECONDS (default 25) for it to load, and save the screen as PNG, so the
# legend's "Estimated printing times" can be read and set beside the file's own M73 total.
# PrusaSlicer exits at start when its language's locale is missing; a private en_US.UTF-8 is
# compiled into a temporary LOCPATH for it (nothing is installed).
set -e
f=$(realpath "$1"); out=$(realpath "$2"); wait="${3:-25}"
tmp=$(mktemp -d)
localedef -i en_US -f UTF-8 "$tmp/en_US.UTF-8" 2>/dev/null || true
xvfb-run -a -s "-screen 0 1600x1000x24 -fbdir $tmp" sh -c "
  LOCPATH=$tmp LANG=en_US.UTF-8 LC_ALL=en_US.UTF-8 prusa-slicer --gcodeviewer '$f' >/dev/null 2>&1 &
  pid=\$!; sleep $wait; cp $tmp/Xvfb_screen0 $tmp/shot.xwd; kill \$pid" || true
# Xvfb's framebuffer file is an XWD image (32-bit pixels, BGRX); write it as an RGB PNG.
python3 - "$tmp/shot.xwd" "$out" <<'PY'
import struct, sys, zlib
d = open(sys.argv[1], "rb").read()
v = struct.unpack(">25I", d[:100])
header, w, h, bytes_per_line, ncolors = v[0], v[4], v[5], v[12], v[19]
off = header + 12 * ncolors
rows = []
for y in range(h):
    row = d[off + y * bytes_per_line: off + y * bytes_per_line + 4 * w]
    rgb = bytearray(3 * w)
    rgb[0::3], rgb[1::3], rgb[2::3] = row[2::4], row[1::4], row[0::4]
    rows.append(b"\0" + bytes(rgb))
def chunk(t, data):
    return struct.pack(">I", len(data)) + t + data + struct.pack(">I", zlib.crc32(t + data))
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
png += chunk(b"IDAT", zlib.compress(b"".join(rows), 6)) + chunk(b"IEND", b"")
open(sys.argv[2], "wb").write(png)
PY
rm -rf "$tmp"
echo "$out"
