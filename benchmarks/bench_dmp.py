"""DMP benchmarks (``make bench``, or ``python benchmarks/bench_dmp.py [--quick]
[--only fit,concurrent,rtf,lockstep] [--checkout DIR]``).

fit         Fit + 2 s open-loop rollout at 1 ms of a 7-DOF, 30-kernel discrete DMP learned
            from a 1000-sample demonstration (target: fit <= 2 ms, rollout <= 5 ms). If
            ``movement_primitives`` is installed, its DMP is timed on the same data.
concurrent  The same timing in two processes at once (spawned, numpy's default BLAS
            threading untouched), each process's medians (same targets): small linear
            algebra that pays BLAS threading slows down several-fold here.
rtf         Real-time factor of "DMP drives the arm" (``build_dmp_arm``, 1 kHz) against the
            same arm tracking the same trajectory with C++ Drake systems only
            (``references.build_trajectory_arm``): median of interleaved rounds
            (target: >= 0.85x the all-C++ rate).
lockstep    Two Simulators of ONE ``build_dmp_arm`` diagram advanced alternately, one 1 ms
            ``AdvanceTo`` at a time for 2 s, against the same two runs one after the other
            with the same per-step calls (target: <= 1.3x): per-run data kept on the System
            instead of the Context makes the two runs evict each other's.
"""

from __future__ import annotations

import multiprocessing
import sys
import time

import numpy as np

from harness import (Stats, import_fit_dmp, interleaved_rounds, real_time_factor, report_rates,
                     run_parts, time_calls)

FIT_TARGET_MS, ROLLOUT_TARGET_MS = 2.0, 5.0


def demonstration():
    from mpdrake.demonstrations import reach_demo
    t, Y = reach_demo()  # 1001 samples at 500 Hz over 2 s
    keep = slice(0, 1000)
    return t[keep], Y[keep]


def fit_and_rollout_times(repeat: int):
    """(fit Stats, rollout Stats, primitive, rollout), in ms; fit and rollout alternate."""
    fit_dmp = import_fit_dmp()
    t, Y = demonstration()
    fit_dmp(t, Y, "denisa2016_discrete").rollout(2.0, 1e-3)  # warm up (imports, caches)
    fit_times, roll_times = [], []
    for _ in range(repeat):
        start = time.perf_counter()
        p = fit_dmp(t, Y, "denisa2016_discrete")
        middle = time.perf_counter()
        roll = p.rollout(2.0, 1e-3)
        fit_times.append(middle - start)
        roll_times.append(time.perf_counter() - middle)
    return Stats(1e3 * np.array(fit_times)), Stats(1e3 * np.array(roll_times)), p, roll


def _verdict(fit: Stats, roll: Stats) -> str:
    ok = fit.median <= FIT_TARGET_MS and roll.median <= ROLLOUT_TARGET_MS
    return f"targets fit <= {FIT_TARGET_MS} ms, rollout <= {ROLLOUT_TARGET_MS} ms: " + (
        "met" if ok else "MISSED")


def bench_fit_and_rollout(quick: bool) -> None:
    print("fit + 2 s rollout @ 1 ms (7 DOF, 30 kernels, 1000 samples), one process:")
    fit, roll, _, rollout = fit_and_rollout_times(10 if quick else 50)
    t, Y = demonstration()
    demo = np.column_stack([np.interp(rollout.t, t, y) for y in Y.T])
    inside = rollout.t <= t[-1]
    rms = float(np.sqrt(np.mean((rollout.position[inside] - demo[inside]) ** 2)))
    print(f"  mpdrake  fit median {fit.median:.3f} ms (range {fit.spread('{:.3f}')})  "
          f"rollout median {roll.median:.3f} ms (range {roll.spread('{:.3f}')})  "
          f"reproduction RMS {1e3 * rms:.4f} mrad  [{_verdict(fit, roll)}]")
    _bench_movement_primitives(t, Y, 3 if quick else 10)


def _bench_movement_primitives(t, Y, repeat: int) -> None:
    try:
        from movement_primitives.dmp import DMP
    except ImportError:
        print("  (movement_primitives not installed: `pip install movement_primitives` to "
              "compare)")
        return

    def mp_fit():
        dmp = DMP(n_dims=7, execution_time=t[-1], dt=1e-3, n_weights_per_dim=30)
        dmp.imitate(t, Y)
        return dmp
    fit, dmp = time_calls(mp_fit, repeat)

    def mp_roll():
        dmp.configure(start_y=Y[0], goal_y=Y[-1])
        return dmp.open_loop(run_t=2.0)
    roll, (T, P) = time_calls(mp_roll, repeat)
    demo = np.column_stack([np.interp(T, t, y) for y in Y.T])
    inside = T <= t[-1]
    rms = float(np.sqrt(np.mean((P[inside] - demo[inside]) ** 2)))
    print(f"  movement_primitives  fit median {fit.median:.3f} ms  rollout median "
          f"{roll.median:.3f} ms  reproduction RMS {1e3 * rms:.4f} mrad")


def _concurrent_worker(barrier, queue, repeat: int) -> None:
    fit_and_rollout_times(1)  # imports and warm-up before both start together
    barrier.wait()
    fit, roll, _, _ = fit_and_rollout_times(repeat)
    queue.put((multiprocessing.current_process().name, fit.values, roll.values))


def bench_concurrent(quick: bool, processes: int = 2) -> None:
    print(f"fit + 2 s rollout, {processes} processes at once (spawned; BLAS threading as "
          "numpy's default):")
    context = multiprocessing.get_context("spawn")
    barrier, queue = context.Barrier(processes), context.Queue()
    workers = [context.Process(target=_concurrent_worker, name=f"process {i + 1}",
                               args=(barrier, queue, 10 if quick else 50))
               for i in range(processes)]
    for w in workers:
        w.start()
    results = sorted(queue.get(timeout=600) for _ in workers)
    for w in workers:
        w.join()
    for name, fit_values, roll_values in results:
        fit, roll = Stats(fit_values), Stats(roll_values)
        print(f"  {name}: fit median {fit.median:.3f} ms (range {fit.spread('{:.3f}')})  "
              f"rollout median {roll.median:.3f} ms (range {roll.spread('{:.3f}')})  "
              f"[{_verdict(fit, roll)}]")


def _reach_primitive():
    from mpdrake.demonstrations import reach_demo
    return import_fit_dmp()(*reach_demo(), "ijspeert2013")


def bench_real_time_factor(quick: bool) -> None:
    from mpdrake.diagrams.arm import build_dmp_arm
    from references import robot_args
    from references import build_trajectory_arm
    duration, rounds = (1.0, 3) if quick else (5.0, 7)
    p = _reach_primitive()
    roll = p.rollout(duration, 1e-3)
    variants = {
        "DMP arm (build_dmp_arm)": lambda: build_dmp_arm(p, *robot_args(build_dmp_arm)).simulator(p.y0),
        "all-C++ TrajectorySource arm": lambda: build_trajectory_arm(
            roll.t, roll.position, roll.velocity).simulator(p.y0),
    }
    print(f"real-time factor, 1 kHz arm, {duration:g} s simulated, {rounds} interleaved rounds:")
    results = interleaved_rounds(variants, rounds, lambda build: real_time_factor(build, duration))
    report_rates(results, [("DMP arm (build_dmp_arm)", "all-C++ TrajectorySource arm", 0.85)])


def _advance(sims, duration: float, dt: float, lockstep: bool) -> float:
    """Per-step AdvanceTo of every simulator, alternating (lockstep) or one run after the
    other; returns the wall time."""
    steps = int(round(duration / dt))
    start = time.perf_counter()
    if lockstep:
        for k in range(1, steps + 1):
            for sim in sims:
                sim.AdvanceTo(k * dt)
    else:
        for sim in sims:
            for k in range(1, steps + 1):
                sim.AdvanceTo(k * dt)
    return time.perf_counter() - start


def bench_lockstep(quick: bool) -> None:
    from mpdrake.diagrams.arm import build_dmp_arm
    from references import robot_args
    duration, rounds, dt = (0.25, 1, 1e-3) if quick else (2.0, 3, 1e-3)
    p = _reach_primitive()
    arm = build_dmp_arm(p, *robot_args(build_dmp_arm))
    print(f"two Simulators of one build_dmp_arm diagram, {duration:g} s each, one "
          f"{1e3 * dt:g} ms AdvanceTo per step, {rounds} interleaved rounds:")
    times = {"one after the other": [], "alternating (lockstep)": []}
    finals = {}
    for r in range(rounds):
        order = [False, True] if r % 2 == 0 else [True, False]
        for lockstep in order:
            sims = [arm.simulator(), arm.simulator()]
            for sim in sims:
                sim.Initialize()
            name = "alternating (lockstep)" if lockstep else "one after the other"
            times[name].append(_advance(sims, duration, dt, lockstep))
            finals[name] = [arm.plant.GetPositions(arm.plant.GetMyContextFromRoot(
                sim.get_context())) for sim in sims]
    for name, values in times.items():
        s = Stats(np.array(values))
        print(f"  {name:24s} wall {s.median:.3f} s (range {s.spread('{:.3f}')})")
    ratio = Stats(np.array(times["alternating (lockstep)"]) / np.array(times["one after the other"]))
    agree = max(float(np.abs(a - b).max()) for a, b in zip(finals["alternating (lockstep)"],
                                                             finals["one after the other"]))
    print(f"  lockstep / one after the other: {ratio.median:.2f}x (range {ratio.spread()})  "
          f"target <= 1.3x: {'met' if ratio.median <= 1.3 else 'MISSED'}; final joint "
          f"positions differ by {agree:.2g} rad")


def main(argv=None) -> None:
    run_parts(__file__, __doc__.splitlines()[0], {"fit": bench_fit_and_rollout, "concurrent": bench_concurrent,
            "rtf": bench_real_time_factor, "lockstep": bench_lockstep}, argv)

if __name__ == "__main__":
    main(sys.argv[1:])
