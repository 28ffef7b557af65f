"""The Utah/MIT hand on a four-joint arm, in a Drake ``MultibodyPlant``.

Modules, from the bottom up:

- :mod:`~drake_grasp.hand.parameters` -- every link length, mass and joint
  limit of the hand, the arm, the table and the objects, in one place
  (validated dataclasses).
- :mod:`~drake_grasp.hand.kinematics` -- Appendix C forward kinematics and
  Jacobians of the finger and the thumb (Eq 52-55), generic over the scalar.
- :mod:`~drake_grasp.hand.manipulability` -- the manipulability index
  (Eq 38-39) and the max-manipulability model of Fig 11, cached on disk.
- :mod:`~drake_grasp.hand.model_files` -- generation of the model files in
  ``models/`` (and of any other object's, into the cache) and a ``Parser``
  helper with the package map.
- :mod:`~drake_grasp.hand.plant` -- the hand/arm in a ``MultibodyPlant``,
  the kinematic queries of the reflex, the arm posture for a palm pose and
  the Meshcat visualizer.
- :mod:`~drake_grasp.hand.reflex` -- the manipulability reflex's
  computations (Eq 40-42): M_sys and its arm gradient, the fingertip
  inverse kinematics, the reflex step, the preshape and the hand's model
  plane (where M_sys is largest: the registration target of Fig 13).
- :mod:`~drake_grasp.hand.contact_geometry` -- the contact geometry of the
  grasp in the loop, in the plane and in space: how a solid rests on the
  table, initial contacts, projection on the object, fingertip targets round
  the vertices and edges, the squeeze, the friction numbers.
- :mod:`~drake_grasp.hand.grasp_measures` -- what decides a spatial hold:
  the pads' torsional friction (soft fingers), the soft-finger
  Ferrari--Canny quality, the least residual of the grasp's facets.
- :mod:`~drake_grasp.hand.hand_systems` -- the hand's ``LeafSystem`` classes: the
  manipulability reflex, the contact measurement, the fingertip targets and
  the perturbation schedule.
- :mod:`~drake_grasp.hand.reach` -- whether the fingers reach a relocation
  the regrasp supervisor considers (the fingertip IK along its way, the arm
  held).
- :mod:`~drake_grasp.hand.grasp_parameters` -- the parameters of the grasp
  in the loop (with the plant's ``MultibodyPlantConfig``).
- :mod:`~drake_grasp.hand.grasp_diagram` -- the Diagram of the grasp in the
  loop (Fig 14).
- :mod:`~drake_grasp.hand.grasp_result` -- what a grasp in the loop measured,
  as named records (the formation, the measures, the hold test, a solid's
  measures, the timing).
- :mod:`~drake_grasp.hand.grasp` -- the grasp in the loop run phase by
  phase (form, squeeze, release, hold, perturb) and its result (Fig 14-15).
- :mod:`~drake_grasp.hand.scenarios` -- the inclined-plane scenario of
  Fig 12-13.
- :mod:`~drake_grasp.hand.hand_figures` -- matplotlib figures (Fig 11-13, 15).

Importing this package does not import pydrake; the modules that need it do.
"""
