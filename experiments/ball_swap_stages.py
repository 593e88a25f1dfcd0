"""The sweep stages of ``ball-swap`` (top-level functions of plain-data specs, so that the
sweep's workers can run them): the demonstrator's session, the cycle replays, the policy
runs (``mpdrake.diagrams.ball_swap``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mpdrake.diagrams.ball_swap import policy_run, replay_cycle, teleoperation_session
from mpdrake.systems.ball_swap.policy import fit_policy


@dataclass(frozen=True)
class SessionSpec:
    trials: int
    cycles_per_trial: int
    random_state: int


def session(spec: SessionSpec) -> dict:
    out = teleoperation_session(spec.trials, spec.cycles_per_trial, spec.random_state)
    step = 5  # keep every 5th 4 ms sample (20 ms) of the recording for the result file
    return {"t": out["t"][::step].tolist(), "q": out["q"][::step].tolist(),
            "balls": out["balls"][::step].tolist(), "t_full": out["t"].tolist(),
            "q_full": out["q"].tolist(), "balls_full": out["balls"].tolist(),
            "thetas": out["thetas"].tolist(), "scores": out["scores"].tolist(),
            "dropped": out["dropped"].tolist(), "trial_duration": out["trial_duration"]}


@dataclass(frozen=True)
class ReplaySpec:
    cycle: int
    t: tuple
    Q: tuple
    balls: tuple
    repeats: int


def replay(spec: ReplaySpec) -> dict:
    verdicts = replay_cycle(np.array(spec.t), np.array(spec.Q), np.array(spec.balls),
                            spec.repeats)
    return {"cycle": spec.cycle, "verdicts": [bool(v) for v in verdicts]}


@dataclass(frozen=True)
class PolicySpec:
    t: tuple
    Q: tuple
    components: int
    tempo: float
    offset: tuple
    cycles: int
    traces: bool = False
    source: str = "demonstrator"


def execute(spec: PolicySpec) -> dict:
    policy = fit_policy(np.array(spec.t), np.array(spec.Q), spec.components)
    run = policy_run(policy, spec.cycles, spec.tempo, np.array(spec.offset))
    out = {"tempo": spec.tempo, "swaps": [bool(s) for s in run["swaps"]],
           "source": spec.source}
    if spec.traces:
        out.update(t=run["t"].tolist(), q=run["q"].tolist(), balls=run["balls"].tolist())
    return out
