"""drake_grasp: the on-line grasp estimator of Grupen & Coelho on Drake.

Layers (each imports only the ones below it; ``LAYERS`` in ``tests/test_layers.py``
is their one statement, see docs/design.md):

1. base -- :mod:`drake_grasp.base`: the scalar helpers and the wrench models every
   object uses, result files, the numerical environment.
2. geometry -- :mod:`drake_grasp.geometry`: the object interface, the polygons, solids,
   polytopes and meshes, the catalog.
3. model -- :mod:`drake_grasp.model`: the sufficiency metric, the regulators, behaviours
   and compositions, the measures, the regrasp supervisor and the estimator's types.
   Layers 1-3 are the math core: pure functions, generic over ``float`` arrays
   (batched), ``AutoDiffXd`` and ``symbolic.Expression``.
4. systems -- :mod:`drake_grasp.systems`: one Drake ``LeafSystem`` per behaviour,
   scalar-convertible, and the builders of the estimator's ``Diagram``.
5. applications -- :mod:`drake_grasp.estimator` (the batched estimator and its
   figures), :mod:`drake_grasp.experiments`, :mod:`drake_grasp.claims`,
   :mod:`drake_grasp.hand`.
6. this public API, then :mod:`drake_grasp.commands` and the ``drake-grasp``
   command line.

The public API is the names of ``__all__``, each loaded from the module that
defines it on first use (PEP 562): importing the package does not import
pydrake. Names that are also modules of the package (``drake_grasp.model.sufficiency``,
``drake_grasp.geometry.catalog``) are not exported: import from those modules
(``from drake_grasp.model.sufficiency import sufficiency``).
"""

import importlib

from drake_grasp.version import __version__  # noqa: F401 - the package's version

#: Each public name and the module (relative to the package) that defines it.
_PUBLIC = {
    # Objects and the catalog.
    "ConvexObject": "geometry.convex_object",
    "PlantGeometry": "geometry.convex_object",
    "Symmetry": "geometry.convex_object",
    "ConvexPolygon": "geometry.polygons",
    "Circle": "geometry.polygons",
    "ConvexPolyhedron": "geometry.solids",
    "Sphere": "geometry.solids",
    "Cylinder": "geometry.solids",
    "Prism": "geometry.solids",
    "get_object": "geometry.catalog",
    "get_solid": "geometry.catalog",
    "catalog_names": "geometry.catalog",
    "solid_names": "geometry.catalog",
    "solids_catalog": "geometry.catalog",
    "MeshPolyhedron": "geometry.meshes",
    "load_mesh_object": "geometry.meshes",
    # Wrench models and the sufficiency metric (Eq 6-19, 25).
    "WrenchModel": "base.wrench",
    "exact_wrench": "base.wrench",
    "first_harmonic_wrench": "base.wrench",
    "facet_model_wrench": "base.wrench",
    "contact_wrench": "base.wrench",
    # Behaviours, regulators and their composition (Eq 17-37).
    "RegulatorOutput": "model.regulators",
    "force_closure": "model.behaviours",
    "moment_closure": "model.behaviours",
    "NamedBehaviour": "model.behaviours",
    "FORCE_CLOSURE": "model.behaviours",
    "MOMENT_CLOSURE": "model.behaviours",
    "WRENCH_CLOSURE_BEHAVIOURS": "model.behaviours",
    "wrench_closure_step": "model.behaviours",
    "LuceParameters": "model.composition",
    "LuceComposition": "model.composition",
    "make_composition": "model.composition",
    "COMPOSITIONS": "model.composition",
    # Measures.
    "frictionless_equilibrium": "model.evaluation",
    "force_closure_quality": "model.evaluation",
    "best_residual": "model.evaluation",
    # The estimator: its types, the batched loop, the systems and the Diagram.
    "EstimatorParameters": "model.estimation_types",
    "EstimateResult": "model.estimation_types",
    "Trajectory": "model.estimation_types",
    "contact_configuration": "model.estimation_types",
    "random_contact_configuration": "model.estimation_types",
    "estimate": "estimator.loop",
    "BehaviourSystem": "systems.behaviour_systems",
    "BehaviourSystem_": "systems.behaviour_systems",
    "ForceClosureBehaviour": "systems.behaviour_systems",
    "ForceClosureBehaviour_": "systems.behaviour_systems",
    "MomentClosureBehaviour": "systems.behaviour_systems",
    "MomentClosureBehaviour_": "systems.behaviour_systems",
    "LuceCompositionSystem": "systems.behaviour_systems",
    "LuceCompositionSystem_": "systems.behaviour_systems",
    "ContactConfigurationIntegrator": "systems.behaviour_systems",
    "ContactConfigurationIntegrator_": "systems.behaviour_systems",
    "add_wrench_closure": "systems.diagrams",
    "build_estimator_diagram": "systems.diagrams",
    "simulate_estimator": "systems.diagrams",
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
