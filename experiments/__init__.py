"""The papers' experiments, each a function ``run(out_dir, quick=False)`` returning a result
with ``summary()``; the CLI runs them as ``mpdrake reproduce NAME``."""

from . import dp_tempo

EXPERIMENTS = {
    "dp-tempo": (dp_tempo.run, "seed 000 Fig. 6: DP-DMP with Ω 4π → 2π, original vs modified phase"),
}
