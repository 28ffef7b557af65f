"""The paper's experiments and the measures that judge them (application layer).

One pipeline serves the planar and the spatial experiment: settings that hold the
estimator's parameters whole, seeded chunks run (and resumed) by the same runner,
the same grasp types, summaries, tables and figures, the results file written last.

* :mod:`~drake_grasp.experiments.batch` -- what the batch experiments share: the
  settings and their record, seeding, chunk files, the resumable run, the files;
* :mod:`~drake_grasp.experiments.execution` -- where the independent tasks run: this
  process, local worker processes or a Dask cluster;
* :mod:`~drake_grasp.experiments.output_folder` -- one output folder, one run: its lock
  and the staging of its files;
* :mod:`~drake_grasp.experiments.runner` -- the batch run of §3.1.4 on the planar
  catalog (Table 1, Fig 9, Fig 10);
* :mod:`~drake_grasp.experiments.spatial` -- the batch run on the solids (3 and 4
  contacts, 6-D measures, the force bound, descent on the exact metric);
* :mod:`~drake_grasp.experiments.grasp_types` -- grasp types up to symmetry;
* :mod:`~drake_grasp.experiments.baselines` -- local optimization of the exact
  metric from the same initial configurations;
* :mod:`~drake_grasp.experiments.sweep` -- the Luce parameter sweep;
* :mod:`~drake_grasp.experiments.tables` -- summaries and tables (Table 1 side by
  side, measures, grasp types; the table of the solids);
* :mod:`~drake_grasp.experiments.error_surface_figures` -- Fig 2-4 and 6: the metric
  and the activation over their spaces;
* :mod:`~drake_grasp.experiments.square_run_figure` -- Fig 7: a run on the square;
* :mod:`~drake_grasp.experiments.luce_parameter_figures` -- Figs 18-20: the Luce
  parameters;
* :mod:`~drake_grasp.experiments.batch_figures` -- the figures of the results: Fig 9,
  Fig 10, the solids' grasp types, the sweep;
* :mod:`~drake_grasp.experiments.figure_makers` -- the figures by name, what each run
  draws;
* :mod:`~drake_grasp.experiments.figure_drawing` -- the figures drawn into PNG files
  (in parallel, kept between runs);
* :mod:`~drake_grasp.experiments.published` -- the paper's Table 1 as data;
* :mod:`~drake_grasp.experiments.progress` -- progress bars.
"""
