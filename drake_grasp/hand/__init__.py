"""The Utah/MIT hand on a four-joint arm, in a Drake ``MultibodyPlant``.

Modules:

- :mod:`~drake_grasp.hand.parameters` -- every link length, mass and joint
  limit of the hand, the arm, the table and the objects, in one place
  (validated dataclasses).
- :mod:`~drake_grasp.hand.kinematics` -- Appendix C forward kinematics and
  Jacobians of the finger and the thumb (Eq 52-55), generic over the scalar.
- :mod:`~drake_grasp.hand.manipulability` -- the manipulability index
  (Eq 38-39) and the max-manipulability model of Fig 11, cached on disk.
- :mod:`~drake_grasp.hand.models` -- generation of the model files in
  ``models/`` and a ``Parser`` helper with the package map.
- :mod:`~drake_grasp.hand.systems` -- the manipulability reflex (Eq 40-42)
  as a Drake ``LeafSystem`` and the fingertip inverse kinematics.
- :mod:`~drake_grasp.hand.scenarios` -- the inclined-plane scenario of
  Fig 12-13.
- :mod:`~drake_grasp.hand.grasp` -- the grasp estimator in the loop with the
  hand, the arm and the object (Fig 14-15) and the hold test.
- :mod:`~drake_grasp.hand.plant` -- the hand/arm in a ``MultibodyPlant`` and
  the kinematic queries of the reflex.
- :mod:`~drake_grasp.hand.figures` -- matplotlib figures (Fig 11-13, 15).

Importing this package does not import pydrake; the modules that need it do.
"""
