"""ikcourse: the helper package of an interactive course on inverse kinematics of robot arms.

Importing the package does nothing but define names: no plotting settings are changed,
nothing is printed, nothing is downloaded. Submodules, one concept each:

* :mod:`ikcourse.arm` – :class:`PlanarArm`: forward kinematics, joint positions, Jacobians.
* :mod:`ikcourse.protocol`, :mod:`ikcourse.workspace`, :mod:`ikcourse.tolerances` – what every
  arm answers (:class:`~ikcourse.protocol.Arm`), the reachable annulus and
  :class:`~ikcourse.workspace.Reachability`, the solvers' thresholds named once.
* :mod:`ikcourse.symbolic`, :mod:`ikcourse.transforms` – the same formulas derived with sympy
  (sums of links, products of homogeneous transforms), lambdified; finite differences.
* :mod:`ikcourse.geometric` – closed-form IK (2-link, 3-link with a tool angle), reachability.
* :mod:`ikcourse.joint_errors` – joint-error propagation, covariance ellipses, Monte Carlo.
* :mod:`ikcourse.singularity`, :mod:`ikcourse.wrist` – manipulability, rank, velocity
  ellipses, left/right/SVD inverses; the 3-R wrist.
* :mod:`ikcourse.solvers`, :mod:`ikcourse.methods`, :mod:`ikcourse.seeding`,
  :mod:`ikcourse.redundancy` – :func:`solve` / :class:`IKResult`: Newton, transpose, pinv,
  DLS, LM, joint limits, seeded restarts; null-space motion.
* :mod:`ikcourse.heuristics`, :mod:`ikcourse.practice` – CCD and FABRIK (the solvers of games
  and animation); every solver under one call, :func:`~ikcourse.practice.solve_with`.
* :mod:`ikcourse.diffik`, :mod:`ikcourse.weighted` – differential IK as a QP with joint and
  speed limits, null-space secondary tasks (manipulability, joint centring); weighted pose error.
* :mod:`ikcourse.linesearch` – Newton with a backtracking (Armijo) line search on ½‖F‖²
  (notebook 06: the cure for the full step's overshoot).
* :mod:`ikcourse.trajectory`, :mod:`ikcourse.linearization` – time scalings, paths,
  resolved-rate following; linearization of ODEs at an equilibrium.
* :mod:`ikcourse.spatial` – a 6-DOF arm from a DH table (the PUMA 560), its Jacobian and IK
  branches: :mod:`ikcourse.rotations`, :mod:`ikcourse.dh`, :mod:`ikcourse.puma` in one namespace.
* :mod:`ikcourse.landscape`, :mod:`ikcourse.plotting`, :mod:`ikcourse.artists`,
  :mod:`ikcourse.artists3d`, :mod:`ikcourse.colors` – ‖F(θ)‖ over a grid; drawing arms.
* :mod:`ikcourse.widgets` – interactive explorers (ipywidgets + ipympl), one module each.
* :mod:`ikcourse.exercises` – self-checking exercises, one module per notebook.
"""

from ikcourse.arm import PlanarArm, wrap_angle
from ikcourse.solvers import IKResult, solve

__all__ = ["IKResult", "PlanarArm", "solve", "wrap_angle"]
__version__ = "0.1.0"
