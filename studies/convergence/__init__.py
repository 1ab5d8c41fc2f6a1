"""How converged is a number? The one Richardson estimator and the sequences it judges.

* :mod:`.richardson`: observed order, extrapolated value and error bound from refinement
  levels (any refinement ratio), and :class:`~.richardson.ConvergenceResult`;
* :mod:`.rod`: the 1D rod refined (element counts doubled or lengths halved);
* :mod:`.nested`: nested uniform refinement of one 3D base mesh (P1, P2), the faceting sweep
  over base sizes and the clamped-prism order check (method checks);
* :mod:`.certified`: the certified 3D axial frequencies on graded curved meshes refined until
  every error bar is below the request.
"""
