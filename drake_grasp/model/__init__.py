"""The grasp model (math core): the paper's metrics, behaviours and their composition, the
standard measures and the regrasp supervisor, scalar-generic where the paper differentiates.

* :mod:`~drake_grasp.model.sufficiency` -- the sufficiency metric, gradient and Hessian (Eq 10–15);
* :mod:`~drake_grasp.model.regulators` -- the quadratic regulators of Appendix B;
* :mod:`~drake_grasp.model.composition` -- Luce's rule and the controller (Eq 32–37, App D);
* :mod:`~drake_grasp.model.behaviours` -- force closure and moment closure (Table 2, Eq 16–31);
* :mod:`~drake_grasp.model.evaluation` -- the standard grasp measures;
* :mod:`~drake_grasp.model.regrasp` -- the regrasp supervisor;
* :mod:`~drake_grasp.model.estimation_types` -- the estimator's parameters, contact
  configurations and results.
"""
