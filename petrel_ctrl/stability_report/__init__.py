"""The stability report: trim PETREL across its envelope, linearise, analyse, write.

:func:`build` runs the sections below, each guarded so that a failure is recorded (and
shown in the report) while the others go on, and writes into ``out_dir``:

* ``summary.json``: every number in the report (the HTML is rendered from it alone);
* ``index.html``: the report, with relative links to its figures;
* ``fig_*.png``: eigenvalue maps, Bode plots, linear-vs-nonlinear steps, trim maps.

Sections: trim families and the trim table; modes at every trim point and the stability
verdict; eigenvalue maps; design channels (transfer functions, Bode); controllability
and observability; validity of the linearisation; the tuned PID autopilots (margins and
closed-loop poles); the MPC (unconstrained closed-loop eigenvalues, PID against MPC on
the cruise scenarios); the paper validation table.

Submodules: :mod:`.context` (what the sections share, the row formatters),
:mod:`.sections` (the registry :data:`SECTIONS`: a new section is one function there),
:mod:`.verdict` (the stability verdict from what was analysed), :mod:`.document` (:func:`build`
and the HTML page).
"""

from __future__ import annotations

from .context import SENSORS, format_number
from .document import ReportResult, build, sections_named
from .sections import SECTIONS
from .verdict import verdict

__all__ = ["ReportResult", "build", "sections_named", "verdict", "SENSORS", "SECTIONS", "format_number"]
