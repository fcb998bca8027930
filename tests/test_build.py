"""The build refuses what would give a broken plugin."""
import os
import subprocess

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _configure(tmp_path, source_dir):
    build = tmp_path / "build"
    return subprocess.run(["cmake", "-S", REPO, "-B", str(build), f"-DYADE_SOURCE_DIR={source_dir}",
                           "-DFDEM_BUILD_PLUGIN=ON", "-DPython3_EXECUTABLE=/usr/bin/python3"],
                          capture_output=True, text=True, timeout=300)


def test_configure_refuses_a_yade_tree_of_another_version(tmp_path):
    fake = tmp_path / "yade-2022.01a"
    (fake / "core").mkdir(parents=True)
    (fake / "core" / "Omega.hpp").write_text("// not the real thing\n")
    (fake / "RELEASE").write_text("2022.01a\n")
    out = _configure(tmp_path, fake)
    assert out.returncode != 0
    assert "2022.01a" in out.stderr and "2023.02a" in out.stderr


def test_configure_explains_a_missing_yade_tree(tmp_path):
    out = _configure(tmp_path, tmp_path / "nowhere")
    assert out.returncode != 0
    assert "No YADE source tree" in out.stderr and "scripts/setup" in out.stderr
