"""The Drake systems of the estimator (systems layer).

* :mod:`~drake_grasp.systems.behaviour_systems` -- one ``LeafSystem`` per behaviour, the Luce
  composition, the contact-configuration integrator and the regrasp supervisor's system;
* :mod:`~drake_grasp.systems.diagrams` -- the builders of the estimator's ``Diagram`` (Fig 14,
  the wrench-closure branch).
"""
