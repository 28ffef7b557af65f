"""drake_grasp: the on-line grasp estimator of Grupen & Coelho on Drake.

Layers (each imports only the ones above it):

1. math core -- :mod:`~drake_grasp.scalar`, :mod:`~drake_grasp.objects`,
   :mod:`~drake_grasp.wrench`, :mod:`~drake_grasp.sufficiency`,
   :mod:`~drake_grasp.behaviours`: pure functions, generic over ``float``
   arrays (batched), ``AutoDiffXd`` and ``symbolic.Expression``.
2. systems -- :mod:`~drake_grasp.systems`: one Drake ``LeafSystem`` per
   behaviour, scalar-convertible.
3. diagrams -- :mod:`~drake_grasp.diagrams`: builders that wire the systems.
4. applications -- :mod:`~drake_grasp.estimator`, the ``drake-grasp`` CLI,
   experiments, analysis and figures.

Importing the package does not import pydrake; the modules that need it do.
"""

__version__ = "0.1.0"
