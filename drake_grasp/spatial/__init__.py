"""Spatial grasps on solids: experiments (3 and 4 contacts, standard 6-D measures,
descent on the exact metric) and figures. The models live in the math core
(:mod:`drake_grasp.solids`, :mod:`drake_grasp.wrench`, :mod:`drake_grasp.behaviours`)."""
