"""The public API exported from ``drake_grasp``: lazy (importing the package does not import
pydrake), complete, and made of the objects the defining modules hold."""

import subprocess
import sys
import types
from pathlib import Path

import pytest

import drake_grasp

ROOT = Path(__file__).resolve().parents[1]

#: Names a library user needs (docs/api.md's examples use them).
REQUIRED = (
    "get_object", "catalog_names", "solid_names", "ConvexPolygon", "Circle", "ConvexPolyhedron", "Sphere",
    "Cylinder", "Prism", "ConvexObject", "EstimatorParameters", "EstimateResult", "estimate",
    "build_estimator_diagram", "simulate_estimator", "add_wrench_closure", "ForceClosureBehaviour",
    "MomentClosureBehaviour", "BehaviourSystem", "LuceCompositionSystem", "ContactConfigurationIntegrator",
    "force_closure", "moment_closure", "LuceParameters", "make_composition", "COMPOSITIONS", "exact_wrench",
    "frictionless_equilibrium", "force_closure_quality", "best_residual",
    "ExperimentConfig", "run_experiment", "SpatialExperimentConfig", "run_spatial_experiment", "SweepConfig",
    "run_sweep", "all_claims", "get_claim", "GraspParameters", "run_grasp", "run_inclined_plane",
)


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}, timeout=120)


def test_importing_the_package_does_not_import_pydrake():
    run = _python("import drake_grasp, sys; assert 'pydrake' not in sys.modules; "
                  "assert 'estimate' in dir(drake_grasp); assert 'pydrake' not in sys.modules")
    assert run.returncode == 0, run.stderr


def test_the_api_holds_the_names_a_library_needs():
    missing = [name for name in REQUIRED if name not in drake_grasp.__all__]
    assert not missing
    assert drake_grasp.__all__ == sorted(drake_grasp.__all__)


@pytest.mark.parametrize("name", drake_grasp.__all__)
def test_every_public_name_resolves_to_what_its_module_defines(name):
    value = getattr(drake_grasp, name)
    assert not isinstance(value, types.ModuleType)
    assert name in dir(drake_grasp)
    defined_in = getattr(value, "__module__", None)
    if isinstance(value, (type, types.FunctionType)):
        assert defined_in.startswith("drake_grasp.") and not defined_in.startswith("drake_grasp.commands")
        assert getattr(sys.modules[defined_in], name) is value


def test_star_import_binds_every_public_name():
    namespace = {}
    exec("from drake_grasp import *", namespace)
    assert set(drake_grasp.__all__) <= set(namespace)


def test_no_public_name_shadows_a_module_of_the_package():
    modules = {path.stem for path in (ROOT / "drake_grasp").glob("*.py")} | {
        path.name for path in (ROOT / "drake_grasp").iterdir() if (path / "__init__.py").is_file()}
    assert not set(drake_grasp.__all__) & modules
    run = _python("import drake_grasp.model.sufficiency, types\n"
                  "import drake_grasp\n"
                  "assert isinstance(drake_grasp.model.sufficiency, types.ModuleType)\n"
                  "assert drake_grasp.model.sufficiency.sufficiency is not None\n")
    assert run.returncode == 0, run.stderr


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        getattr(drake_grasp, "no_such_name")
