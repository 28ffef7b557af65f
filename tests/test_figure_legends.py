"""The figures say what they draw: every mark in a legend, lengths in mm and angles in degrees,
Greek symbols (never ``eps_S``), digits named as the docs name them, integer ticks for counts, and
labels legible at a page's width. Each figure is rendered from small, cheap inputs (the hand's
figures in tests/test_hand_grasp.py, tests/test_hand_grasp3d.py and tests/test_hand_reflex.py, from
the runs those tests make anyway)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from drake_grasp.geometry.catalog import get_object, get_solid
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate

#: What no figure may write: code identifiers and plain-text symbols where the docs use others.
FORBIDDEN = ("eps_", "finger_", "A_FC", "[m]", "[rad]")


def legend_texts(ax) -> list:
    legend = ax.get_legend()
    return [] if legend is None else [text.get_text() for text in legend.get_texts()]


def figure_texts(figure) -> list:
    """Every text of ``figure``: titles, axis labels, legends, annotations."""
    from matplotlib.text import Text

    texts = [text.get_text() for text in figure.findobj(Text)]
    for ax in figure.axes:
        texts += [ax.get_xlabel(), ax.get_ylabel(), ax.get_title()] + legend_texts(ax)
    return [text for text in texts if text]


def assert_says_what_it_draws(figure):
    texts = figure_texts(figure)
    wrong = sorted({text for text in texts for word in FORBIDDEN if word in text})
    assert not wrong, wrong


def test_the_forbidden_words_are_found():
    import matplotlib.pyplot as plt

    figure, ax = plt.subplots()
    ax.set_xlabel("x [m]")
    with pytest.raises(AssertionError, match=r"x \[m\]"):
        assert_says_what_it_draws(figure)
    plt.close(figure)


def _scale_bars(ax) -> list:
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    return [artist.txt_label.get_text() for artist in ax.get_children() if isinstance(artist, AnchoredSizeBar)]


def test_the_planar_estimate_figure_has_a_scale_and_a_legend_for_its_arrows():
    import matplotlib.pyplot as plt

    from drake_grasp.estimator.estimate_figures import estimate_figure

    square = get_object("square")
    result = estimate(square, [0.3, 2.0], EstimatorParameters(max_steps=40), record_trajectory=True)
    figure = estimate_figure(square, result)
    panel = figure.axes[0]
    assert legend_texts(panel) == ["initial contacts", "final contacts", "contact forces (inward normals)",
                                   "contact paths (colours of (b))", "centroid"]
    assert _scale_bars(panel) == ["20 mm"]  # the square is 80 mm across
    assert legend_texts(figure.axes[1]) == ["contact 1", "contact 2"]
    assert figure.axes[1].get_ylabel() == r"$\theta_k$ (deg)"
    assert legend_texts(figure.axes[3]) == [r"$\epsilon_{FC}$", r"$\epsilon_{MC}$", r"$\epsilon_S$ (exact)"]
    assert_says_what_it_draws(figure)
    plt.close(figure)


def test_the_spatial_estimate_figure_names_its_size_and_its_arrows():
    import matplotlib.pyplot as plt

    from drake_grasp.estimator.estimate_figures import spatial_estimate_figure

    cube = get_solid("cube")
    result = estimate(cube, [[0.3, 0.2], [2.0, -0.1], [4.0, 0.4]], EstimatorParameters(max_steps=20),
                      record_trajectory=True)
    figure = spatial_estimate_figure(cube, result)
    legend = figure.axes[0].get_legend()
    assert legend.get_title().get_text() == "object 80 mm across"
    assert legend_texts(figure.axes[0])[:3] == ["initial contacts", "final contacts",
                                                "contact forces (inward normals)"]
    assert figure.axes[1].get_ylabel() == "contact coordinate (deg)"
    assert r"$\theta_1$" in legend_texts(figure.axes[1]) and r"$\phi_3$" in legend_texts(figure.axes[1])
    assert_says_what_it_draws(figure)
    plt.close(figure)


@pytest.fixture(scope="module")
def small_results():
    from drake_grasp.experiments.runner import ExperimentConfig, run_experiment

    return run_experiment(ExperimentConfig(objects=("regular_pentagon", "irregular_pentagon"), contacts=(2, 3),
                                           trials=5, variants=("published", "improved"), measures=False))


def test_fig_10_counts_trials_in_whole_numbers(small_results):
    import matplotlib.pyplot as plt

    from drake_grasp.experiments.batch_figures import figure_step_histograms

    figure = figure_step_histograms(small_results)
    figure.canvas.draw()
    for ax in figure.axes:
        ticks = [tick for tick in ax.get_yticks() if ax.get_ylim()[0] <= tick <= ax.get_ylim()[1]]
        assert ticks and all(float(tick).is_integer() for tick in ticks), ticks
        assert ax.get_ylabel() == "trials"
        assert [text.split(":")[0] for text in legend_texts(ax)[:2]] == ["published", "improved"]
    assert_says_what_it_draws(figure)
    plt.close(figure)


def test_fig_9_reads_at_a_page_width(small_results):
    import matplotlib.pyplot as plt

    from drake_grasp.experiments.batch_figures import figure_grasp_types

    figure = figure_grasp_types(small_results, "published")
    page = 6.5 / figure.get_size_inches()[0]  # the figure shrunk to a 6.5 in column
    titles = [ax.title for ax in figure.axes if ax.get_title()]
    assert titles and all(title.get_fontsize() * page >= 6.0 for title in titles)
    assert all(r"$\epsilon_S$" in title.get_text() for title in titles)
    assert_says_what_it_draws(figure)
    plt.close(figure)


@pytest.mark.parametrize("name", ["fig02_square_force_model", "fig03_square_first_harmonic",
                                  "fig04_circle_three_contacts", "fig07_square_dynamics"])
def test_the_model_figures_name_every_mark(name):
    import matplotlib.pyplot as plt

    from drake_grasp.experiments.figure_makers import model_figures

    figure = model_figures()[name]()
    legends = [legend_texts(ax) for ax in figure.axes]
    expected = {
        "fig02_square_force_model": [["$f_x$", "$f_y$", "$m_z$"], None, None],
        "fig03_square_first_harmonic": [None, None, None],
        "fig04_circle_three_contacts": [["contacts", "contact forces (inward normals)", "contact paths so far",
                                         "centroid"]],
        "fig07_square_dynamics": [["initial contacts", "final contacts", "contact forces (inward normals)",
                                   "contact paths (one colour each)", "centroid"]],
    }[name]
    for legend, wanted in zip(legends, expected):
        assert legend, name
        if wanted is not None:
            assert legend == wanted
    if name.startswith(("fig02", "fig03")):
        attractors = [text for text in legends[1] if text.startswith("attractor")]
        assert attractors and all(text in legends[2] for text in attractors)  # only the kinds drawn
    if name.startswith("fig07"):
        assert r"switching line $A_{FC}$ = 0.5" in legends[3]
    assert_says_what_it_draws(figure)
    plt.close(figure)


def test_the_sweep_figure_says_what_its_markers_mean():
    import matplotlib.pyplot as plt

    from drake_grasp.experiments.batch_figures import figure_sweep

    points = [{"r": r, "theta": theta, "sigma": 500.0, "average_score": 0.5, "worst_score": 0.2}
              for r in (0.0, 0.01) for theta in (-math.pi / 4, 0.0)]
    figure = figure_sweep({"points": points, "best": points[0], "config": {"variant": "published", "trials": 5}})
    texts = [text.get_text() for legend in figure.legends for text in legend.get_texts()]
    assert texts == ["best: r = 0, θ = -45.0°, σ = 500", "published: r = 0.01, θ = 0°, σ = 500"]
    assert figure.axes[0].get_ylabel() == "θ (deg)" and figure.axes[0].get_yticklabels()[0].get_text() == "-45°"
    plt.close(figure)


def _fingertip_result(paths):
    return SimpleNamespace(digits=("thumb", "finger_1", "finger_2", "finger_3"),
                           fingertips_in_hand=np.asarray(paths, float))


def test_fig_12_names_traces_that_lie_on_one_another_together():
    from drake_grasp.hand.hand_figures import figure_fingertip_trajectories

    steps = np.linspace(0.0, 0.01, 5)
    thumb = np.stack([0.16 + steps, np.zeros(5), -0.02 + steps], axis=-1)
    finger = np.stack([0.18 + steps, np.zeros(5), 0.01 - steps], axis=-1)
    apart = finger + np.array([0.0, 0.0, 0.01])
    figure = figure_fingertip_trajectories(_fingertip_result(np.stack([thumb, finger, finger, apart], axis=1)))
    ax = figure.axes[0]
    assert legend_texts(ax) == ["thumb", "finger 1 = finger 2 (one path in this view)", "finger 3", "start", "end"]
    assert ax.get_xlabel() == "$x_H$ (approach) (mm)" and ax.get_ylabel() == "$z_H$ (mm)"
    assert max(line.get_xdata().max() for line in ax.get_lines()) == pytest.approx(190.0)  # mm
    assert_says_what_it_draws(figure)
    apart_all = np.stack([thumb, finger, finger + 0.01, finger + 0.02], axis=1)
    assert legend_texts(figure_fingertip_trajectories(_fingertip_result(apart_all)).axes[0])[:4] == [
        "thumb", "finger 1", "finger 2", "finger 3"]
