"""``epicycle --help`` loads only the command line itself: no pint, NumPy, SciPy or pydantic;
``epicycle info`` adds pydantic and nothing else of them."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
HEAVY = ("pint", "numpy", "scipy", "pydantic", "numba", "matplotlib", "h5py")

# Runs the console script's entry point as `epicycle ARGS` does, then lists what it loaded.
_PROBE = """
import sys
from epicycle.cli import main
sys.argv = ["epicycle", *{args!r}]
try:
    main()
except SystemExit:
    pass
print(" ".join(sorted(m for m in {heavy!r} if m in sys.modules)), file=sys.stderr)
"""


def _heavy_modules_loaded(*args: str) -> tuple[str, str]:
    code = _PROBE.format(args=list(args), heavy=HEAVY)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    return done.stdout, done.stderr.splitlines()[-1]


@pytest.mark.parametrize("args", [["--help"], [], ["--version"]])
def test_the_tools_help_loads_no_heavy_library(args):
    _, loaded = _heavy_modules_loaded(*args)
    assert loaded == ""


@pytest.mark.parametrize("command", ["info", "stiffness", "simulate", "diagnose", "sweep"])
def test_a_commands_help_loads_no_heavy_library_but_typers_own_pydantic(command):
    # Typer (0.29) coerces a command's parameters with pydantic TypeAdapters, so
    # parsing any command's options loads pydantic; nothing else is loaded for --help.
    out, loaded = _heavy_modules_loaded(command, "--help")
    assert "Usage: epicycle" in out
    assert set(loaded.split()) <= {"pydantic"}


@pytest.mark.parametrize(
    "args",
    [[], *(["--gearset", str(path)] for path in sorted(EXAMPLES.glob("*.toml")))],
    ids=lambda args: Path(args[-1]).name if args else "li2017",
)
def test_info_loads_the_schema_but_no_numerical_library(args):
    # info validates the description (pydantic) and solves its kinematics exactly in
    # rational arithmetic: no NumPy, and the examples' units need no pint. (That pydantic
    # is seen shows the probe sees what a command loads.)
    out, loaded = _heavy_modules_loaded("info", *args)
    assert "Mesh, assembly-phase and hunting-tooth frequencies" in out
    assert loaded == "pydantic"
