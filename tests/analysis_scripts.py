"""The scripts of ``analysis/`` as modules, for the tests (each loaded once, by its name)."""

import importlib.util
import sys
from pathlib import Path

ANALYSIS = Path(__file__).resolve().parents[1] / "analysis"


def analysis_script(name: str):
    """The module of ``analysis/<name>.py``."""
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, ANALYSIS / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]
