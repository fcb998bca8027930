# SPDX-License-Identifier: GPL-2.0-or-later
"""What a new user reaches first: help(fdem) lists the verbs, fdem.SUBMODULE works without its own
import, scripts/yade-fdem --help starts with our usage."""
import os
import pydoc
import re
import subprocess

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
YADE_FDEM = os.path.join(REPO, "scripts", "yade-fdem")


def test_help_lists_every_verb():
    pytest.importorskip("yade", reason="needs scripts/yade-fdem --python -m pytest")
    import fdem
    text = pydoc.render_doc(fdem, renderer=pydoc.plaintext)
    functions = text[text.index("\nFUNCTIONS\n"):]
    for name in fdem.__all__:
        if callable(getattr(fdem, name)) and not isinstance(getattr(fdem, name), type):
            assert re.search(rf"^    {name}\(", functions, re.M), name
    for name in ("add_body", "engines", "run", "energy", "joints", "time_steps"):
        assert f"``{name}``" in fdem.__doc__, name  # the module docstring names them too


def test_submodule_by_attribute_in_a_fresh_process():
    """``fdem.output.ParaviewWriter`` as the README writes it, with no ``import fdem.output``."""
    out = subprocess.run([YADE_FDEM, "--python", "-c", "import fdem; print(fdem.output.ParaviewWriter.__name__, "
                          "fdem.polyhedra.__name__, 'output' in dir(fdem))"],
                         check=True, capture_output=True, text=True, timeout=120).stdout
    assert out.split()[-3:] == ["ParaviewWriter", "fdem.polyhedra", "True"]  # after YADE's banner


def test_wrapper_help_starts_with_our_usage():
    out = subprocess.run([YADE_FDEM, "--help"], capture_output=True, text=True, timeout=120).stdout
    ours, _, yade = out.partition("YADE's own options")
    assert ours.startswith("Run Debian's YADE with the yade-fdem plugin")
    assert "scripts/yade-fdem --python ARGS" in ours and "usage: yade" in yade
