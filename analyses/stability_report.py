"""Build the stability report (same as `petrel-ctrl report`).

    python analyses/stability_report.py [--params FILE] [--out DIR] [--quick]
"""

import sys

from petrel_ctrl.cli import main

if __name__ == "__main__":
    main(["report", *sys.argv[1:]])
