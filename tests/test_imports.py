"""Import-time contracts, each checked in a fresh interpreter."""

import json
import subprocess
import sys


def _run(code: str) -> str:
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    return out.stdout.strip()


def test_import_does_no_symbolic_or_solver_work():
    # sympy, cvxpy and matplotlib are imported on demand only (by symbolic,
    # by building an LMI problem, by plotting), so importing the numeric
    # core stays cheap.
    code = (
        "import sys, tspaper, tspaper.ts, tspaper.arm.dynamics, tspaper.arm.models; "
        "print(sorted(m for m in ('sympy', 'cvxpy', 'matplotlib') if m in sys.modules))"
    )
    assert _run(code) == "[]"


def test_generic_ts_package_never_imports_the_arm_or_the_paper():
    # The boundary of issue 7: tspaper.ts (and its LMI layer) is generic.
    # Building and solving a design must not pull in tspaper.arm or
    # tspaper.paper, not even lazily.
    code = """
import json, sys
import numpy as np
import tspaper.ts, tspaper.ts.lmi as lmi
A = np.array([[0.0, 1.0], [2.0, 0.0]]); B = np.array([[0.0], [1.0]])
d = lmi.design_pdc([(A, B), (A + 0.1, B)], 0.5, relaxation="fang",
                   constraints=(lmi.InputBound(50.0, x0=[[0.1, 0.0]]),))
report = {"certified": bool(d.report.certified),
          "simplex": lmi.simplex_check(d).worst < 0,
          "leaked": sorted(m for m in sys.modules
                           if m.split(".")[:2] in (["tspaper", "arm"], ["tspaper", "paper"]))}
print(json.dumps(report))
"""
    report = json.loads(_run(code).splitlines()[-1])
    assert report["certified"] and report["simplex"]
    assert report["leaked"] == []


def test_arm_package_never_imports_the_paper():
    # tspaper.arm is reusable for another arm: what the article printed comes
    # in from tspaper.paper (e.g. audit.comparison_setup), never the reverse.
    import ast
    from pathlib import Path

    arm = Path(__file__).resolve().parents[1] / "tspaper" / "arm"
    found = []
    for path in sorted(arm.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                name = ("." * node.level) + (node.module or "")
                if "paper" in name.split("."):
                    found.append(f"{path.name}: from {name}")
            elif isinstance(node, ast.Import):
                found += [
                    f"{path.name}: import {a.name}"
                    for a in node.names
                    if "paper" in a.name.split(".")
                ]
    assert not found
