"""The base of the package (lowest layer): what every other module may use.

* :mod:`~drake_grasp.base.scalar` -- the scalar-generic helpers of the math core (float,
  ``AutoDiffXd`` and symbolic arrays);
* :mod:`~drake_grasp.base.wrench` -- the wrench models of a contact and the grasp matrix
  (Eq 6–9, 16, 18–19, 25, 29), which every object uses;
* :mod:`~drake_grasp.base.io` -- result files: atomic writes, strict JSON, safe names;
* :mod:`~drake_grasp.base.environment` -- the numerical environment a result was computed in.
"""
