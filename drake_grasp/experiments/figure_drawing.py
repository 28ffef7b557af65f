"""Drawing the figures of the experiments into PNG files: pyplot on the Agg backend, a tight
layout that measures each Axes once, the picture of a figure, the pictures kept between runs
and :func:`write_figures` (in parallel by the workers of an execution). The figures themselves
are in :mod:`~drake_grasp.experiments.error_surface_figures`,
:mod:`~drake_grasp.experiments.square_run_figure`,
:mod:`~drake_grasp.experiments.luce_parameter_figures` and
:mod:`~drake_grasp.experiments.batch_figures`; their names in
:mod:`~drake_grasp.experiments.figure_makers`.
"""

from __future__ import annotations

import numpy as np

#: zlib level of the figures' PNG files: 1 encodes several times faster than Pillow's
#: default (6), for files a few per cent larger; the pixels are the same.
PNG_COMPRESSION = 1


def pyplot():
    """matplotlib.pyplot on the Agg backend (headless)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def tight_layout(figure, **options):
    """``figure.tight_layout(**options)`` that leaves no layout engine on the figure, so that
    saving it does not draw it once more only to lay it out again, and that measures each
    Axes once (the same picture).

    Matplotlib's tight layout measures every Axes twice (a second pass to fit the grid into
    ``rect``) while nothing moves in between; here the second pass reuses the first's
    measures.
    """
    from matplotlib.layout_engine import TightLayoutEngine

    measured = {}

    def measure_once(ax, measure):
        def get_tightbbox(renderer=None, *args, **kwargs):
            key = (id(ax), id(renderer), args, tuple(sorted(kwargs.items())))
            if key not in measured:
                measured[key] = measure(renderer, *args, **kwargs)
            return measured[key]

        return get_tightbbox

    axes = list(figure.axes)
    for ax in axes:
        ax.get_tightbbox = measure_once(ax, ax.get_tightbbox)
    try:
        TightLayoutEngine(**options).execute(figure)
    finally:
        for ax in axes:
            del ax.get_tightbbox


def prepare_drawing() -> None:
    """Import what the figures draw with and lay out some text once (fonts, mathtext), so that
    worker processes forked afterwards start with it (the pictures do not change)."""
    import io

    import mpl_toolkits.mplot3d  # noqa: F401 - the 3-D figures
    import scipy.spatial  # noqa: F401 - zonotope

    plt = pyplot()
    figure, ax = plt.subplots(figsize=(1, 1))
    ax.set_title(r"$\epsilon_S$ 1.0")
    figure.savefig(io.BytesIO(), format="png", dpi=10)
    plt.close(figure)


def render_figure(make, dpi: int = 110, float_errors=None) -> bytes:
    """The PNG of the figure ``make()`` (then closed).

    ``float_errors``: numpy's handling of floating-point errors while the figure is saved
    (``numpy.errstate`` arguments; e.g. mplot3d's projection of far points overflows).
    """
    import io

    plt = pyplot()
    figure = make()
    buffer = io.BytesIO()
    try:
        with np.errstate(**(float_errors or {})):
            figure.savefig(buffer, format="png", dpi=dpi, pil_kwargs={"compress_level": PNG_COMPRESSION})
    finally:
        plt.close(figure)
    return buffer.getvalue()


def figure_cache_directory():
    """Where the pictures of the figures that depend on the code alone are kept between runs:
    ``$DRAKE_GRASP_FIGURE_CACHE``, else ``$DRAKE_GRASP_CACHE/figures`` (default
    ``~/.cache/drake_grasp/figures``)."""
    import os
    from pathlib import Path

    if os.environ.get("DRAKE_GRASP_FIGURE_CACHE"):
        return Path(os.environ["DRAKE_GRASP_FIGURE_CACHE"])
    return Path(os.environ.get("DRAKE_GRASP_CACHE", Path.home() / ".cache" / "drake_grasp")) / "figures"


def _drawing_environment() -> bytes:
    """What a picture depends on besides its maker: this drake_grasp (version and source), Python,
    matplotlib (its settings, FreeType, the default font), numpy and scipy."""
    import sys

    import matplotlib
    import scipy
    from matplotlib import ft2font
    from matplotlib.font_manager import FontProperties, findfont

    from drake_grasp.experiments.execution import package_version

    pyplot()  # pyplot settles some settings on import
    settings = sorted((key, repr(value)) for key, value in matplotlib.rcParams.items()
                      if not key.startswith(("backend", "interactive", "toolbar")))
    return repr((package_version(), sys.version, matplotlib.__version__, ft2font.__freetype_version__,
                 findfont(FontProperties()), np.__version__, scipy.__version__, settings)).encode()


def _picture_key(make, dpi, float_errors) -> str:
    import hashlib
    import pickle

    data = pickle.dumps((make, dpi, float_errors), protocol=4) + _drawing_environment()
    return hashlib.sha256(data).hexdigest()[:24]


def _cached_picture(name: str, key: str):
    try:
        return (figure_cache_directory() / f"{name}-{key}.png").read_bytes()
    except OSError:
        return None


def _keep_picture(name: str, key: str, data: bytes) -> None:
    """Keep the picture of ``name`` for later runs (one per figure: older ones removed)."""
    from drake_grasp.base.io import atomic_write_bytes

    folder = figure_cache_directory()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for old in folder.glob(f"{name}-*.png"):
            old.unlink(missing_ok=True)
        atomic_write_bytes(folder / f"{name}-{key}.png", data)
    except OSError:  # no cache: the figure is drawn again next time
        pass


class FigureDrawing:
    """Figures being drawn (:meth:`start`), written into a folder when done (:meth:`finish`);
    see :func:`write_figures`."""

    def __init__(self, makers: dict, dpi: int = 110, float_errors=None, execution=None, reusable=()):
        self.makers, self.dpi, self.float_errors, self.execution = dict(makers), dpi, float_errors, execution
        self.pictures, self.keys, self.group = {}, {}, None
        for name in reusable:
            if name in self.makers:
                key = _picture_key(self.makers[name], dpi, float_errors)
                data = _cached_picture(name, key)
                if data is None:
                    self.keys[name] = key
                else:
                    self.pictures[name] = data

    def start(self) -> "FigureDrawing":
        """Submit the figures to draw (with an ``execution``, its workers start drawing them)."""
        from drake_grasp.experiments.execution import Execution

        execution = self.execution if self.execution is not None else Execution()
        # The figures of results first: they are the largest.
        order = [name for name in self.makers if name not in self.pictures and name not in self.keys]
        order += [name for name in self.makers if name in self.keys]
        self._execution = execution
        self.group = execution.submit(render_figure, {name: (self.makers[name], self.dpi, self.float_errors)
                                                      for name in order})
        return self

    def finish(self, out_dir, progress=None) -> dict:
        """Write every picture into ``out_dir/<name>.png`` as it is done; ``{name: path}`` in
        the order of the makers."""
        from pathlib import Path

        from drake_grasp.base.io import atomic_write_bytes

        paths = {}

        def store(name, data):
            paths[name] = str(atomic_write_bytes(Path(out_dir) / f"{name}.png", data))
            if name in self.keys:
                _keep_picture(name, self.keys[name], data)
            if progress is not None:
                progress(name)

        for name, data in self.pictures.items():
            store(name, data)
        self._execution.gather(self.group, on_result=store)
        return {name: paths[name] for name in self.makers}


def write_figures(makers: dict, out_dir, progress=None, dpi: int = 110, float_errors=None, execution=None,
                  reusable=()) -> dict:
    """Draw and save every figure of ``makers`` as ``out_dir/<name>.png`` (atomically);
    returns ``{name: path}`` in the order of ``makers``.

    With ``execution`` (an open :class:`~drake_grasp.experiments.execution.Execution`) the
    figures are drawn in parallel by its workers (``makers`` must then be picklable, as those
    of :func:`model_figures` are) and written here as they arrive; the pictures are the same.
    The figures named in ``reusable`` depend on the code alone (:func:`model_figures`): their
    pictures are kept in :func:`figure_cache_directory` and reused while the code, matplotlib
    and its settings are the same. ``float_errors``: see :func:`render_figure`.
    """
    drawing = FigureDrawing(makers, dpi, float_errors, execution, reusable).start()
    return drawing.finish(out_dir, progress)
