"""The README's scripts run as printed."""
import os
import re
import subprocess

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_readme_minimal_script_runs(tmp_path):
    with open(os.path.join(REPO, "README.md")) as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), flags=re.S)
    assert blocks, "README.md must show a minimal script"
    script = tmp_path / "minimal.py"
    script.write_text(blocks[0])
    run = subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), "--python", str(script)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    assert "'total'" in run.stdout  # it printed the energy ledger


def test_readme_case_layer_example_runs(tmp_path):
    with open(os.path.join(REPO, "README.md")) as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), flags=re.S)
    example = [b for b in blocks if "fdem.cases" in b]
    assert example, "README.md must show the case layer"
    script = tmp_path / "case.py"
    script.write_text(example[0])
    run = subprocess.run([os.path.join(REPO, "scripts", "yade-fdem"), "--python", str(script)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    v, v_eq34, _ = (float(x) for x in run.stdout.split()[-3:])
    assert abs(v / v_eq34 - 1) < 1e-5  # Eq. 34 (measured 1.05e-6: the contact settling in)
