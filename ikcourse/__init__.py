"""ikcourse: the helper package of an interactive course on inverse kinematics of robot arms.

Importing the package does nothing but define names: no plotting settings are changed,
nothing is printed, nothing is downloaded. Submodules, one concept each:

* :mod:`ikcourse.arm` – :class:`PlanarArm`: forward kinematics, joint positions, Jacobians.
* :mod:`ikcourse.symbolic` – the same formulas derived with sympy, and their lambdified versions.
* :mod:`ikcourse.landscape` – the residual norm ‖F(θ)‖ over a grid of configurations.
* :mod:`ikcourse.plotting` – drawing arms, workspaces and landscapes with matplotlib.
* :mod:`ikcourse.widgets` – interactive explorers (ipywidgets + ipympl).
* :mod:`ikcourse.exercises` – self-checking exercises.
"""

from ikcourse.arm import PlanarArm, wrap_angle
from ikcourse.solvers import IKResult, solve

__all__ = ["IKResult", "PlanarArm", "solve", "wrap_angle"]
__version__ = "0.1.0"
