"""Human-in-the-loop ball swapping (the thesis "Dexterous Manipulation with a Robotic Hand",
Ch. 4), the numpy side: the hand's finger sines (``fingers``), the swap criterion
(``detector``), cycle cutting, replay loops and the flattest-acceleration choice (``cycles``),
linear PCA (``pca``), the autonomous policy from a rhythmic DMP (``policy``), the simulated
demonstrator and its learning (``demonstrator``) and its tracker block
(``demonstrator_system``). The worlds and runs are in ``mpdrake.diagrams.ball_swap_world``
and ``mpdrake.diagrams.ball_swap``."""
