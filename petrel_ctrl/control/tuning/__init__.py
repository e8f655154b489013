"""PID tuning from the linear models, the way a designer uses MATLAB's pidtune.

For a SISO plant G(s) and a target (crossover frequency or automatic, phase margin,
default 60 deg, gain margin >= 6 dB), the controller

    C(s) = kp + ki / s + kd s / (t_f s + 1),   ki = kp wc / a,   t_f = (kd / kp) / N

is solved exactly at the crossover wc so that C(j wc) G(j wc) = 1 at the phase
-180 deg + PM, with the zero-order hold's half-sample delay e^(-s h/2) included in G.
Without a given wc the highest crossover on a grid whose design meets the phase margin,
the gain margin and closed-loop stability is taken (the fastest loop the margins allow).
Every design is checked afterwards by independent margins of the loop with the delay as a
Pade approximant, and reported with the achieved margins, closed-loop bandwidth and step
metrics.

Cascades: inner loops are tuned first; the outer plant is the inner loop closed on the
multivariable linear model, and the outer crossover is kept a factor ``separation`` below
the inner one.

Submodules: :mod:`.loop` (targets, tuned loops and the loop quantities they are judged by),
:mod:`.design` (the crossover search, :func:`tune_pid`).
"""

from __future__ import annotations

from ...errors import TuningError
from .design import tune_pid
from .loop import LoopTarget, TunedLoop, close_loop_on, dominant_damping, noise_gain, pid_tf

__all__ = [
    "LoopTarget", "TunedLoop", "pid_tf", "tune_pid", "close_loop_on", "TuningError",
    "noise_gain", "dominant_damping"
]
