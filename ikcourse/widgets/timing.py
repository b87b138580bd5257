"""One timing panel for every notebook: a button that times callables on demand.

Timings vary from machine to machine and run to run, so nothing is measured until the
button is pressed and no timing lands in a stored notebook output. :func:`timing_panel` times
any callables; :func:`ikcourse.widgets.damping.solve_timing_panel` is it applied to ``solve``
per method.
"""

from __future__ import annotations

import ipywidgets as widgets

from ikcourse._validate import positive_int

__all__ = ["timing_panel"]


def timing_panel(tasks: dict, *, repeats: int = 7, baseline: str | None = None,
                 per: dict | None = None, unit: str = "µs", heading: str | None = None
                 ) -> widgets.VBox:
    """A button that times some callables when clicked and shows medians and ratios.

    Timings vary from run to run, so a notebook keeps them out of its stored, compared
    output: nothing is timed until the button is pressed.

    Parameters
    ----------
    tasks : dict of str -> callable
        What to time, by label; each callable takes no argument.
    repeats : int
        Calls per task; the median is shown.
    baseline : str, optional
        The label every ratio is relative to (default: the first task).
    per : dict of str -> int, optional
        Divide a task's time by this count (e.g. the number of targets it solves).
    unit : {"µs", "ms"}
    heading : str, optional
        The header of the time column (default ``"median of <repeats>"``).

    Returns
    -------
    ipywidgets.VBox
        ``children[0]`` is the button, ``children[1]`` the HTML table.

    Examples
    --------
    >>> panel = timing_panel({"sum": lambda: sum(range(100)), "sorted": lambda: sorted(range(100))})
    >>> button, table = panel.children
    >>> button.click()
    >>> "sorted" in table.value and "ratio" in table.value
    True
    """
    import statistics
    import time

    if not tasks:
        raise ValueError("tasks must name at least one callable")
    repeats = positive_int(repeats, "repeats")
    baseline = baseline or next(iter(tasks))
    if baseline not in tasks:
        raise ValueError(f"baseline must be one of the task labels, got {baseline!r}")
    if unit not in ("µs", "ms"):
        raise ValueError(f"unit must be 'µs' or 'ms', got {unit!r}")
    per = per or {}
    scale = 1e6 if unit == "µs" else 1e3
    button = widgets.Button(description="measure timings", icon="clock-o",
                            layout=widgets.Layout(width="180px"))
    table = widgets.HTML("<i>Press the button: timings depend on the machine and vary run to "
                         "run, so they are not stored in the notebook.</i>")

    def run(_=None):
        table.value = "<i>measuring…</i>"
        medians = {}
        for label, fn in tasks.items():
            fn()  # warm up
            times = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                fn()
                times.append(time.perf_counter() - t0)
            medians[label] = statistics.median(times) / per.get(label, 1)
        base = medians[baseline]
        rows = "".join(
            f"<tr><td>{label}</td><td style='text-align:right'>{t * scale:,.2f} {unit}</td>"
            f"<td style='text-align:right'>{t / base:.2f}×</td></tr>" for label, t in medians.items())
        table.value = (f"<table><tr><th>what</th><th>{heading or f'median of {repeats}'}</th>"
                       f"<th>ratio to “{baseline}”</th></tr>{rows}</table>")

    button.on_click(run)
    return widgets.VBox([button, table])
