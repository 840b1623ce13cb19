"""Wall time and real-time factor of single simulated trials."""

from __future__ import annotations

import time

__all__ = ["bench_trial"]


def bench_trial(strategy: str, task: str, duration_s: float = 30.0, repeats: int = 3) -> dict:
    """Best-of-``repeats`` wall time of one ``duration_s`` trial with participant 1."""
    from takeover.driver.population import Population
    from takeover.road.library import load_scenario
    from takeover.sim.simulator import simulate

    sc = load_scenario(task)
    pop = Population(2, 0)
    best = float("inf")
    for _ in range(repeats):
        drv = None if strategy == "automation" else pop.make_driver(1)
        t0 = time.perf_counter()
        simulate(sc, strategy, driver=drv, seed=0, duration_s=duration_s)
        best = min(best, time.perf_counter() - t0)
    return {"wall_s": best, "realtime_factor": duration_s / best}
