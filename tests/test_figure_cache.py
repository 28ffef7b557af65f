"""The figures that depend on the code alone are drawn once and reused, the same pictures."""

from functools import partial

import matplotlib

from drake_grasp.experiments.figure_drawing import figure_cache_directory, write_figures

DRAWN = []


def _line(label: str):
    import matplotlib.pyplot as plt

    DRAWN.append(label)
    figure, ax = plt.subplots(figsize=(2, 2))
    ax.plot([0, 1], [1, 0])
    ax.set_title(label)
    return figure


def test_a_reusable_figure_is_drawn_once_and_reused_while_nothing_changes(tmp_path, monkeypatch):
    monkeypatch.setenv("DRAKE_GRASP_FIGURE_CACHE", str(tmp_path / "cache"))
    assert figure_cache_directory() == tmp_path / "cache"
    makers = {"kept": partial(_line, "kept"), "fresh": partial(_line, "fresh")}
    DRAWN.clear()
    first = write_figures(makers, tmp_path, reusable=("kept",))
    assert list(first) == ["kept", "fresh"] and sorted(DRAWN) == ["fresh", "kept"]
    pictures = {name: (tmp_path / f"{name}.png").read_bytes() for name in makers}
    (tmp_path / "again").mkdir()
    DRAWN.clear()
    write_figures(makers, tmp_path / "again", reusable=("kept",))
    assert DRAWN == ["fresh"]  # the reusable one came from the cache
    assert {name: (tmp_path / "again" / f"{name}.png").read_bytes() for name in makers} == pictures
    # Another setting of matplotlib (or another maker) draws it again, and keeps one picture per figure.
    monkeypatch.setitem(matplotlib.rcParams, "lines.linewidth", 3.0)
    DRAWN.clear()
    write_figures(makers, tmp_path / "again", reusable=("kept",))
    assert DRAWN == ["fresh", "kept"]
    assert len(list((tmp_path / "cache").glob("kept-*.png"))) == 1
