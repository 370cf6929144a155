#!/usr/bin/env python3
"""The mesh ladder of docs/memory.md: each rung is one `ribbonfab predict --json` of the
half-ring in its own process under /usr/bin/time -v (its peak RSS), niced so that it yields
to other work. Prints one Markdown table row per rung.
Usage: memory_ladder.py BINARY TRIANGLES..."""
import json
import os
import re
import subprocess
import sys
import tempfile

SPEC = """name = "ladder"
[ribbon]
mid_radius_mm = 60.0
width_mm = 10.0
opening_deg = 180.0
thickness_mm = 0.25
kappa_per_mm = 0.157
poisson = 0.36
[solver]
target_triangles = {t}
"""

binary = sys.argv[1]
print("| target | triangles | estimated peak (MiB) | measured peak RSS (MiB) | measured / estimated "
      "| VmHWM (MiB) | iterations | estimated time (s) | wall time (s) |")
print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
worst = 1.0
for t in map(int, sys.argv[2:]):
    with tempfile.TemporaryDirectory() as d:
        spec = os.path.join(d, "ladder.toml")
        with open(spec, "w") as f:
            f.write(SPEC.format(t=t))
        env = dict(os.environ)
        env.pop("RIBBONFAB_MEMORY_LIMIT_MB", None)
        p = subprocess.run(["/usr/bin/time", "-v", "nice", "-n", "19", binary, "predict", spec,
                            "--json", "--quiet"], capture_output=True, text=True, env=env)
    if p.returncode != 0:
        print(f"| {t} | refused or failed: {p.stderr.strip().splitlines()[0]} |")
        continue
    r = json.loads(p.stdout)
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1)) * 1024
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", p.stderr).group(1)
    secs = 0.0
    for part in wall.split(":"):
        secs = 60 * secs + float(part)
    m = r["memory"]
    est = m["estimated_peak_bytes"]
    ratio = rss / est
    worst = max(worst, ratio, 1 / ratio)
    mib = lambda b: f"{b / 2**20:.0f}"
    print(f"| {t} | {r['triangles']} | {mib(est)} | {mib(rss)} | {ratio:.2f} | "
          f"{mib(m['measured_peak_bytes'] or 0)} | {r['iterations']} | {m['estimated_s']:.1f} | {secs:.1f} |",
          flush=True)
print(f"\nworst ratio (either way): {worst:.2f}")
