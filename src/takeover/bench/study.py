"""Study wall time and peak memory, each in a fresh subprocess."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time

__all__ = ["bench_study", "bench_reproduce"]

_CHILD = r"""
import json, resource, sys, time
from takeover.study.config import StudyConfig
from takeover.study.runner import run_study
n, jobs, out, figures = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], sys.argv[4] == "1"
t0 = time.perf_counter()
run_study(StudyConfig(participants=n), out, jobs=jobs, quiet=True, figures=figures)
wall = time.perf_counter() - t0
me = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
print(json.dumps({"wall_s": wall, "rss_main_mib": me, "rss_worker_max_mib": kids}))
"""


def bench_study(n: int, jobs: int, figures: bool = False) -> dict:
    """``n`` participants x (A, B) x (baseline, proposed) with ``jobs`` workers.

    Peak RSS is reported for the main process and for the largest worker;
    their sum with ``jobs`` workers bounds the study's footprint.
    """
    with tempfile.TemporaryDirectory() as d:
        out = subprocess.run([sys.executable, "-c", _CHILD, str(n), str(jobs), d + "/study", "1" if figures else "0"],
                             check=True, capture_output=True, text=True)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    res["rss_total_bound_mib"] = res["rss_main_mib"] + jobs * res["rss_worker_max_mib"]
    res["trials"] = 4 * n
    return res


def bench_reproduce(jobs: int = 2) -> dict:
    """End-to-end ``takeover reproduce`` (104 trials, statistics, figures, report)."""
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "takeover.cli", "reproduce", "--out", d + "/r", "--jobs", str(jobs),
                        "--quiet"], check=True, capture_output=True, text=True)
        return {"wall_s": time.perf_counter() - t0}
