"""Progress bars on stderr for long runs (tqdm), off when quiet or not a terminal."""

from __future__ import annotations

import sys


class _Silent:
    """A stand-in for a tqdm bar that shows nothing."""

    def update(self, count: int = 1):
        pass

    def set_postfix_str(self, text: str):
        pass

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def progress_bar(total: int, description: str, quiet: bool = False, stream=None):
    """A tqdm bar of ``total`` steps on stderr, or a silent one.

    The bar is shown only when ``quiet`` is false and the stream is a terminal.
    """
    stream = stream if stream is not None else sys.stderr
    if quiet or not getattr(stream, "isatty", lambda: False)():
        return _Silent()
    from tqdm import tqdm

    return tqdm(total=total, desc=description, file=stream, leave=False, dynamic_ncols=True)
