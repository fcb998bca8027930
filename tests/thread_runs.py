# SPDX-License-Identifier: GPL-2.0-or-later
"""Running a scene with OMP_NUM_THREADS = n in its own process (yade 2023.02a's O.numThreads has no
setter, so the thread count is fixed per process): the one helper of the one-versus-two-thread tests."""
import json
import os
import subprocess

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TESTS = os.path.join(REPO, "tests")
_PREFIX = "RESULT "


def run_with_threads(body, threads, timeout=600):
    """Run the Python ``body`` (it may import the test modules; it ends with ``result(obj)``) under
    ``scripts/yade-fdem --python`` with ``threads`` OpenMP threads; returns ``obj`` (JSON-able) with
    ``threads``, the process's O.numThreads, added."""
    script = (f"import json, sys\nsys.path.insert(0, {TESTS!r})\nfrom yade import O\n"
              f"def result(obj):\n    print({_PREFIX!r} + json.dumps(dict(obj, threads=O.numThreads)))\n" + body)
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    run = subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), "--python", "-c", script], env=env,
                         capture_output=True, text=True, timeout=timeout)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    line = [ln for ln in run.stdout.splitlines() if ln.startswith(_PREFIX)][-1]
    out = json.loads(line[len(_PREFIX):])
    assert out["threads"] == threads, f"asked for {threads} OpenMP threads, the process ran {out['threads']}"
    return out
