"""The papers' experiments, each a function ``run(out_dir, quick=False)`` returning a result
with ``summary()``; the CLI runs them as ``mpdrake reproduce NAME``."""

from . import cmp_collision, cmp_table1, dp_tempo

EXPERIMENTS = {
    "dp-tempo": (dp_tempo.run, "seed 000 Fig. 6: DP-DMP with Ω 4π → 2π, original vs modified phase"),
    "cmp-table1": (cmp_table1.run, "seed 001 Table I / Fig. 2: pick-and-place, 5 masses x 8 "
                                   "stiffnesses x M_robot, M_task, CMP"),
    "cmp-collision": (cmp_collision.run, "seed 001 Figs. 4-5: collision with a soft obstacle, "
                                         "stiff vs compliant vs CMP"),
}
