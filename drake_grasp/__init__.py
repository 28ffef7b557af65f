"""drake_grasp: the on-line grasp estimator of Grupen & Coelho on Drake.

Layers (each imports only the ones below it; ``LAYERS`` in ``tests/test_layers.py``
is their one statement, see docs/design.md):

1. core -- scalar helpers, the objects and their interface
   (:mod:`~drake_grasp.convex_object`, :mod:`~drake_grasp.objects`,
   :mod:`~drake_grasp.solids`, :mod:`~drake_grasp.meshes`, :mod:`~drake_grasp.catalog`), the wrench models,
   the sufficiency metric, the regulators, behaviours and compositions, the
   measures and the estimator's types: pure functions, generic over ``float``
   arrays (batched), ``AutoDiffXd`` and ``symbolic.Expression``.
2. systems -- :mod:`~drake_grasp.systems`: one Drake ``LeafSystem`` per
   behaviour, scalar-convertible.
3. diagrams -- :mod:`~drake_grasp.diagrams`: builders that wire the systems.
4. applications -- the batched estimator, experiments, claims, the hand and
   arm, figures.
5. this public API, then the ``drake-grasp`` command line.

The public API is the names of ``__all__``, each loaded from the module that
defines it on first use (PEP 562): importing the package does not import
pydrake. Names that are also modules of the package (``drake_grasp.sufficiency``,
``drake_grasp.catalog``) are not exported: import from those modules
(``from drake_grasp.sufficiency import sufficiency``).
"""

import importlib

from .version import __version__  # noqa: F401 - the package's version

#: Each public name and the module (relative to the package) that defines it.
_PUBLIC = {
    # Objects and the catalog.
    "ConvexObject": "convex_object",
    "PlantGeometry": "convex_object",
    "Symmetry": "convex_object",
    "ConvexPolygon": "objects",
    "Circle": "objects",
    "ConvexPolyhedron": "solids",
    "Sphere": "solids",
    "Cylinder": "solids",
    "Prism": "solids",
    "get_object": "catalog",
    "get_solid": "catalog",
    "catalog_names": "catalog",
    "solid_names": "catalog",
    "solids_catalog": "catalog",
    "MeshPolyhedron": "meshes",
    "load_mesh_object": "meshes",
    # Wrench models and the sufficiency metric (Eq 6-19, 25).
    "WrenchModel": "wrench",
    "exact_wrench": "wrench",
    "first_harmonic_wrench": "wrench",
    "facet_model_wrench": "wrench",
    "contact_wrench": "wrench",
    # Behaviours, regulators and their composition (Eq 17-37).
    "RegulatorOutput": "regulators",
    "force_closure": "behaviours",
    "moment_closure": "behaviours",
    "NamedBehaviour": "behaviours",
    "FORCE_CLOSURE": "behaviours",
    "MOMENT_CLOSURE": "behaviours",
    "WRENCH_CLOSURE_BEHAVIOURS": "behaviours",
    "wrench_closure_step": "behaviours",
    "LuceParameters": "composition",
    "LuceComposition": "composition",
    "make_composition": "composition",
    "COMPOSITIONS": "composition",
    # Measures.
    "frictionless_equilibrium": "evaluation",
    "force_closure_quality": "evaluation",
    "best_residual": "evaluation",
    # The estimator: its types, the batched loop, the systems and the Diagram.
    "EstimatorParameters": "estimation",
    "EstimateResult": "estimation",
    "Trajectory": "estimation",
    "contact_configuration": "estimation",
    "random_contact_configuration": "estimation",
    "estimate": "estimator",
    "BehaviourSystem": "systems",
    "BehaviourSystem_": "systems",
    "ForceClosureBehaviour": "systems",
    "ForceClosureBehaviour_": "systems",
    "MomentClosureBehaviour": "systems",
    "MomentClosureBehaviour_": "systems",
    "LuceCompositionSystem": "systems",
    "LuceCompositionSystem_": "systems",
    "ContactConfigurationIntegrator": "systems",
    "ContactConfigurationIntegrator_": "systems",
    "add_wrench_closure": "diagrams",
    "build_estimator_diagram": "diagrams",
    "simulate_estimator": "diagrams",
    # The experiments (docs/experiments.md, docs/spatial.md).
    "ExperimentConfig": "experiments.runner",
    "run_experiment": "experiments.runner",
    "SpatialExperimentConfig": "experiments.spatial",
    "run_spatial_experiment": "experiments.spatial",
    "SweepConfig": "experiments.sweep",
    "run_sweep": "experiments.sweep",
    # The claims of the paper, checked (docs/claims.md).
    "all_claims": "claims.registry",
    "get_claim": "claims.registry",
    # The hand and arm (docs/hand.md).
    "GraspParameters": "hand.grasp_parameters",
    "run_grasp": "hand.grasp",
    "run_inclined_plane": "hand.scenarios",
}

__all__ = sorted(_PUBLIC)


def __getattr__(name):
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
