"""What GraspLab's plotting scripts share: the bad-input convention and matplotlib without a display.

Imported by scripts/plot_study.py, plot_trace.py and plot_turn.py (Python puts a script's own folder
first on its import path, so nothing needs installing).
"""
import sys

import matplotlib

matplotlib.use("Agg")


def bad_input(message):
    """Bad input: the message on stderr and exit code 2 (GraspLab's convention)."""
    print(message, file=sys.stderr)
    sys.exit(2)
