"""The grasp estimator as an application: its batched run and the figures of one estimate.

* :mod:`~drake_grasp.estimator.loop` -- the estimator run as a loop over control steps (the
  float path, batched over trials);
* :mod:`~drake_grasp.estimator.estimate_figures` -- the figures of one estimate (Fig 4, Fig 7
  in the paper's manner), planar and spatial;
* :mod:`~drake_grasp.estimator.figure_panels` -- the panels that the figures of an estimate
  and of the grasp in the loop (:mod:`~drake_grasp.hand.hand_figures`) share: activation
  profile, closure errors, contact paths, contacts with their inward normals.
"""
