"""The reports of the documentation: the summaries of the commands' results (what
``docs/results/data/*.json`` holds) and the tables of ``docs/results/*.md`` rendered from them,
one module per source family; :mod:`drake_grasp.reports.sources` lists them.
``analysis/docs_results.py`` runs the commands, writes the summaries and embeds the tables."""
