"""Child process of the fault-injection tests: build one tiny table, print a JSON report.

Usage: python _build_child.py OUT [RESOLUTION]; prints "ready" once imported (the parent
times its kill from there), then the build's report as one JSON line.
"""
import json
import sys

from chainslit.tables import build as tablebuild

out = sys.argv[1]
resolution = sys.argv[2] if len(sys.argv) > 2 else "gap=12,tilt=8,tile=4"
print("ready", flush=True)
rep = tablebuild.build_table(2, 3.0, options={"lubrication": False}, resolution=resolution,
                             out=out, scheduler="serial", check_samples=0, progress=False)
print(json.dumps({"computed": [list(t) for t in rep["computed"]], "tiles": rep["tiles"],
                  "path": str(rep["path"])}), flush=True)
