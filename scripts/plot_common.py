"""What GraspLab's plotting scripts share: the bad-input convention, Wilson intervals and matplotlib
without a display.

Imported by scripts/plot_study.py, plot_trace.py, plot_turn.py and plot_error.py (Python puts a
script's own folder first on its import path, so nothing needs installing).
"""
import math
import sys

import matplotlib

matplotlib.use("Agg")


def bad_input(message):
    """Bad input: the message on stderr and exit code 2 (GraspLab's convention)."""
    print(message, file=sys.stderr)
    sys.exit(2)


def wilson(k, n, z=1.959963984540054):
    """Wilson score interval of k successes in n trials, as fractions."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)
