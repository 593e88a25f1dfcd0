"""Human-in-the-loop ball swapping (the thesis "Dexterous Manipulation with a Robotic Hand",
Chapter 4): the hand's finger sines, the swap criterion, cycle cutting and choice, PCA, the
rhythmic-DMP policy and the simulated demonstrator. The worlds are in ``mp.worlds``.

Every public block and function of ``mpdrake.systems.ball_swap``; ``mpdrake.ball_swap.__all__``
lists them."""

from mpdrake.systems import ball_swap as _method
from mpdrake.systems.ball_swap import *  # noqa: F403  (its __all__)

__all__ = list(_method.__all__)
