"""Run the benchmark suite: ``python benchmarks/run.py [--json FILE] [--quick]``.

Same as ``takeover bench``; results are recorded in ``docs/performance.md``.
"""

import sys

from takeover.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
