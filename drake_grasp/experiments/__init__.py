"""The paper's experiments and the measures that judge them (application layer).

* :mod:`~drake_grasp.experiments.runner` -- the batch run of §3.1.4 (Table 1,
  Fig 9, Fig 10) with resume;
* :mod:`~drake_grasp.experiments.grasp_types` -- grasp types up to symmetry;
* :mod:`~drake_grasp.experiments.baselines` -- local optimization of the exact
  metric from the same initial configurations;
* :mod:`~drake_grasp.experiments.sweep` -- the Luce parameter sweep;
* :mod:`~drake_grasp.experiments.tables` -- Table 1 side by side, rates;
* :mod:`~drake_grasp.experiments.figures` -- the figures;
* :mod:`~drake_grasp.experiments.published` -- the paper's Table 1 as data.
"""
