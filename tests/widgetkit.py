"""Helpers of the widget tests: counting an explorer's full draws, checking that a move is blitted."""

from __future__ import annotations

from typing import Callable

import numpy as np


def watch_full_draws(figure) -> list:
    """Draw ``figure`` once (an explorer caches its static background then) and return the list
    that every later full draw appends to. ``draw_idle`` is made a real draw, as the browser
    makes it, so a callback that asks for one counts as a full redraw too."""
    canvas = figure.canvas
    full: list = []
    canvas.mpl_connect("draw_event", full.append)
    canvas.draw_idle = canvas.draw
    canvas.draw()
    return full


def assert_blitted(figure, move: Callable[[], object], label: str = "a move") -> list:
    """After a first full draw, ``move()`` must change the pixels without a second full draw;
    returns the list of full draws (for further moves)."""
    full = watch_full_draws(figure)
    before = np.asarray(figure.canvas.buffer_rgba()).copy()
    move()
    assert len(full) == 1, f"{label} caused a full redraw"
    assert not np.array_equal(before, np.asarray(figure.canvas.buffer_rgba())), f"{label} changed nothing on screen"
    return full
