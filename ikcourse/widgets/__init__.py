"""Interactive explorers built from ipywidgets and an ipympl canvas.

Design rules every explorer in the course follows:

* The figure is made once (:func:`make_figure`); callbacks move existing artists
  (``set_data``, ``set_text``) and ask for a redraw with ``draw_idle()``. No figure is
  rebuilt on a slider move, so a callback costs a few milliseconds.
* The figure lives on an ipympl canvas created directly, **without** switching the
  notebook's matplotlib backend: static figures in the same notebook stay ordinary
  inline PNGs, and nothing is shown twice.
* State changes go through widget values, so tests can drive an explorer headlessly
  (``explorer.sliders[0].value = 30``) and then inspect its artists.
* Display an explorer by ending a cell with it (it has a ``_repr_mimebundle_``) or
  with ``display(explorer)``.

Modules: :mod:`ikcourse.widgets.base` (``make_figure``, ``Explorer``, ``JointExplorer``, ``angle_slider``) and one
module per explorer (:mod:`ikcourse.widgets.fk`: ``FKExplorer``, ...).
"""

from ikcourse.widgets.base import Explorer, JointExplorer, angle_slider, make_figure
from ikcourse.widgets.fk import FKExplorer

__all__ = ["Explorer", "FKExplorer", "JointExplorer", "angle_slider", "make_figure"]
