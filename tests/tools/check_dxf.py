#!/usr/bin/env python3
"""Strict, independent check of ribbonfab's DXF files: each must load with ezdxf.readfile
and pass doc.audit() with no error and no fix; the layers, entity types and the DXF version
are checked too. Usage: check_dxf.py FILE.dxf..."""
import sys

import ezdxf

failed = False
bad = 0
for path in sys.argv[1:]:
    doc = ezdxf.readfile(path)
    auditor = doc.audit()
    msp = doc.modelspace()
    kinds = sorted({e.dxftype() for e in msp})
    layers = {layer.dxf.name: layer.dxf.color for layer in doc.layers}
    problems = [f"audit error {e.code}: {e.message}" for e in auditor.errors] + [
        f"audit fix {f.code}: {f.message}" for f in auditor.fixes]
    if doc.dxfversion != "AC1009":
        problems.append(f"version {doc.dxfversion}, expected AC1009 (R12)")
    if not set(kinds) <= {"LINE", "ARC", "CIRCLE"}:
        problems.append(f"entity types {kinds}")
    if layers.get("CUT") != 1 or layers.get("SCORE") != 5:
        problems.append(f"layers {layers}")
    if any(e.dxf.color != 256 for e in msp):
        problems.append("an entity colour is not BYLAYER")
    if len(msp) == 0:
        problems.append("no entities")
    status = "FAIL" if problems else "ok"
    print(f"{status} {path}: {doc.dxfversion}, {len(msp)} entities {kinds}, "
          f"{len(auditor.errors)} audit errors, {len(auditor.fixes)} fixes")
    for p in problems:
        print(f"    {p}")
    failed = failed or bool(problems)
    bad += bool(problems)
print(f"check_dxf: {len(sys.argv) - 1 - bad} passed, {bad} failed")
sys.exit(1 if failed else 0)
