"""Reproduce the paper's section-4 simulations (same as `petrel-ctrl paper`).

    python analyses/paper_scenarios.py [--params FILE] [--out DIR] [--json]
"""

from petrel_ctrl.cli import main

if __name__ == "__main__":
    main(["paper", *__import__("sys").argv[1:]])
