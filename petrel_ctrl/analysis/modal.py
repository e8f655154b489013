"""Modes of a linearisation: eigenvalues labelled by the states they move (continuous
or, for a sampled system, judged in the z-plane)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from ..errors import InputError
from ..linearization import linearize
from ..trim import TrimPoint

__all__ = ["MODE_GROUPS", "Mode", "modes"]


#: States each mode label is built from (participation summed over the group).
MODE_GROUPS: dict[str, tuple[str, ...]] = {
    "surge": ("u",),
    "heave": ("w",),
    "pitch": ("q", "theta"),
    "roll": ("p", "phi"),
    "sway": ("v",),
    "yaw": ("r",),
    "heading": ("psi",),
    "depth": ("z",),
}
_ZERO = 1e-8  # |lambda| below this [1/s] is a pure integrator (heading, depth, position)


@dataclass(frozen=True)
class Mode:
    """One eigenvalue of a linear model (a conjugate pair is reported once, im > 0).

    For a discrete-time model (sample time ``dt`` > 0) the z-plane eigenvalue is ``z`` and
    ``eigenvalue`` is its continuous-time equivalent ln(z) / dt, from which the frequency,
    damping and time constant are taken; stability is judged in the z-plane, |z| < 1.

    Attributes
    ----------
    eigenvalue : complex
        [1/s] (continuous equivalent for a discrete model; -inf for z = 0).
    wn : float
        Natural frequency |lambda| [rad/s].
    zeta : float
        Damping ratio -re / |lambda| (1 for a stable real mode, -1 unstable real).
    time_constant : float
        1 / |re| [s] (inf for an integrator).
    period : float or None
        2 pi / im [s] for an oscillatory mode.
    label : str
        What the mode moves (see :func:`modes`); 'UNSTABLE ...' when re > 0.
    participation : dict of str -> float
        Participation factor of each state, summing to 1.
    """

    eigenvalue: complex
    wn: float
    zeta: float
    time_constant: float
    period: float | None
    label: str
    participation: dict[str, float]
    z: complex | None = None
    dt: float = 0.0

    @property
    def stable(self) -> bool:
        """Asymptotically stable: re < 0 [1/s], or |z| < 1 for a discrete model."""
        if self.z is not None:
            return abs(self.z) < 1.0
        return self.eigenvalue.real < 0.0

    @property
    def integrator(self) -> bool:
        """A pure integrator (|lambda| < 1e-8 1/s; for a discrete model |ln z| / dt < 1e-8)."""
        return abs(self.eigenvalue) < _ZERO


def _label(lam: complex, group: Mapping[str, float], *, unstable: bool) -> str:
    """Name a mode by what its eigenvector moves (participation per state group).

    ``unstable`` is the caller's verdict, made on the eigenvalue actually analysed (a
    continuous one's sign, a discrete one's |z|); ``lam``, its continuous equivalent, only
    names the mode.  ``group`` holds every key of :data:`MODE_GROUPS` (0 for a group whose
    states the model lacks), as :func:`modes` builds it.
    """
    g = group
    if abs(lam) < _ZERO:
        top = max(("heading", "depth"), key=g.__getitem__)
        name = f"{top} (integrator)" if g[top] > 0.5 else "neutral (integrator)"
        return name
    lon = g["surge"] + g["heave"] + g["pitch"]
    lat = g["roll"] + g["sway"] + g["yaw"] + g["heading"]
    osc = abs(lam.imag) > 1e-9
    if lon >= lat:
        if osc:
            if g["surge"] > 0.15 and g["pitch"] > 0.15:
                name = "pitch-surge (phugoid-like)"
            elif g["heave"] > 0.3:
                name = "heave-pitch oscillation"
            else:
                name = "pitch pendulum"
        else:
            if g["surge"] >= max(g["heave"], g["pitch"]):
                name = "surge"
            else:
                name = "heave-pitch"
    else:
        roll = g["roll"]
        swy = g["sway"] + g["yaw"]
        if osc:
            name = "roll pendulum" if roll > swy else "sway-yaw (Dutch-roll-like)"
        else:
            if roll > 0.6:
                name = "roll"
            elif abs(lam.real) < 0.15 and roll > 0.15:
                name = "spiral"
            else:
                name = "sway-yaw"
    if lon > 0.25 and lat > 0.25:
        name += ", coupled"
    return ("UNSTABLE " + name) if unstable else name


def _continuous_equivalent(z: complex, dt: float) -> complex:
    """ln(z) / dt [1/s]; z = 0 (a deadbeat mode) maps to -inf."""
    if z == 0:
        return complex(-math.inf, 0.0)
    return complex(np.log(complex(z)) / dt)


def modes(sys: control.StateSpace | TrimPoint) -> list[Mode]:
    """Modes of a linear model, or of the linearisation at a trim point, slowest first.

    A :class:`TrimPoint` is linearised with the ignorable states x, y, z and psi dropped
    (pure integrators that do not feed back).

    Continuous models (``sys.dt`` 0) are judged in the s-plane; discrete ones
    (``sys.dt`` > 0) in the z-plane: each z-plane eigenvalue z is reported with its
    continuous-time equivalent ln(z) / dt, from which the frequency, damping and time
    constant come, and is stable when |z| < 1.  Participation factors p_ki = |v_ki w_ik| / sum_k |v_ki w_ik| (right eigenvector v,
    left eigenvector w, normalised so w_i' v_i = 1) say how much state k takes part in
    mode i; labels come from their sums over :data:`MODE_GROUPS`.  Only the state names
    present in ``sys`` count.
    """
    if isinstance(sys, TrimPoint):
        sys = linearize(sys, drop=("x", "y", "z", "psi"))
    A = _state_matrix(sys)
    names = list(sys.state_labels)
    dt = _sample_time(sys)
    ev, W, V = scipy.linalg.eig(A, left=True, right=True)
    out = []
    for i, e in enumerate(ev):
        if e.imag < -1e-12:
            continue  # each conjugate pair once
        l = _continuous_equivalent(complex(e), dt) if dt else complex(e)
        v, w = V[:, i], W[:, i]
        wv = np.vdot(w, v)
        p = np.abs(v * np.conj(w) / (wv if abs(wv) > 1e-300 else 1.0))
        p = p / p.sum() if p.sum() > 0 else np.full(len(p), 1 / len(p))
        part = {n: float(x) for n, x in zip(names, p)}
        group = {g: sum(part.get(s, 0.0) for s in states) for g, states in MODE_GROUPS.items()}
        wn = float(abs(l))
        zeta = 1.0 if math.isinf(wn) else (float(-l.real / wn) if wn > 0 else 0.0)
        tc = float(1 / abs(l.real)) if abs(l.real) > 1e-14 else math.inf
        period = float(2 * math.pi / l.imag) if l.imag > 1e-9 else None
        stable = abs(e) < 1.0 if dt else l.real < 0.0
        out.append(Mode(complex(l), wn, zeta, tc, period,
                        _label(complex(l), group, unstable=not stable and abs(l) >= _ZERO), part,
                        complex(e) if dt else None, dt))
    return sorted(out, key=lambda m: (abs(m.eigenvalue.real), m.wn))


def _state_matrix(sys: object) -> np.ndarray:
    """The finite A matrix of a state-space model, or an InputError saying what it got."""
    if not isinstance(sys, control.StateSpace):
        raise InputError(f"modes: expected a control.StateSpace with named states or a TrimPoint, got "
                         f"{type(sys).__name__} (the labels are read from the state names)")
    A = np.asarray(sys.A, dtype=float)
    if not np.all(np.isfinite(A)):
        raise InputError(f"modes: the model's A matrix has non-finite entries at "
                         f"{[tuple(map(int, i)) for i in np.argwhere(~np.isfinite(A))][:5]}")
    return A


def _sample_time(sys: control.LTI) -> float:
    """0.0 for a continuous model, the sample time [s] for a discrete one.

    python-control's ``dt = True`` (discrete, unspecified period) has no time scale, so
    frequencies and damping cannot be given: it is rejected.
    """
    dt = sys.dt
    if dt is None or dt is False or dt == 0:
        return 0.0
    if dt is True:
        raise InputError("the model is discrete with an unspecified sample time (dt=True); "
                         "give its sample time [s]")
    return float(dt)
