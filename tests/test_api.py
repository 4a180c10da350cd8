"""The documented Python API (``mbs_gearbox.load/.run/.runup/.modes/.harmonic/.read/.report``) and the
docstring examples of the modules of the NVH results, run as doctests.

The package docstring's example simulates the quick start (rigid housing, 0.02 s recorded), reads the
recording, writes the report with its HTML page and prints the coupled modes; its printed values are what a
reader of the docs sees (bearing names of the model file, the recorded mode types). The README's example must
be that same code, so the README cannot drift from what is tested.
"""

from __future__ import annotations

import doctest
import importlib
import os
import re
from pathlib import Path

import pytest

import mbs_gearbox

ROOT = Path(__file__).resolve().parents[1]

MODULES = [
    "mbs_gearbox.analysis.orders",
    "mbs_gearbox.frequency.harmonic",
    "mbs_gearbox.frequency.modes",
    "mbs_gearbox.part_modes",
    "mbs_gearbox.record.foxglove",
    "mbs_gearbox.record.modes",
    "mbs_gearbox.record.run",
    "mbs_gearbox.report.html",
    "mbs_gearbox.report.summary",
]


def _run_doctests(module) -> doctest.TestResults:
    cwd = os.getcwd()
    os.chdir(ROOT)  # the examples name models/quickstart.toml
    try:
        return doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, verbose=False)
    finally:
        os.chdir(cwd)


@pytest.mark.slow  # a 0.02 s operating point of the quick start and its report: ~30 s
def test_package_docstring_example_runs():
    r = _run_doctests(mbs_gearbox)
    assert r.attempted >= 8 and r.failed == 0, r


@pytest.mark.parametrize("name", MODULES)
def test_module_examples_run(name):
    r = _run_doctests(importlib.import_module(name))
    assert r.failed == 0, r


def test_readme_example_is_the_tested_one():
    """The README's Python block is the package docstring's example, statement for statement."""
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"## Python API.*?```python\n(.*?)```", readme, re.S).group(1)
    code = [ln.split("  #")[0].rstrip() for ln in block.strip().splitlines() if ln.strip()]
    examples = doctest.DocTestParser().get_examples(mbs_gearbox.__doc__)
    statements = [e.source.strip().split("  #")[0].rstrip() for e in examples]
    assert code == statements


def test_api_functions_are_documented():
    for name in ("load", "run", "runup", "modes", "harmonic", "read", "report"):
        f = getattr(mbs_gearbox, name)
        assert callable(f) and (f.__doc__ or "").strip(), name
