"""The one time-series result type of the workbench, for open and closed loop.

:class:`TimeSeries` holds the sample times, the states (the 12 of the model, then the six
actual actuator positions when they were simulated) and the commands, and gives every
channel by name with its unit, as python-control's ``TimeResponseData``, and as a CSV or
.npz file.  :class:`petrel_ctrl.simulate.SimResult` (open loop: adds the model's named
outputs and the segments) and :class:`petrel_ctrl.closed_loop.ClosedLoopResult` (adds the
references, metrics and events) are both one.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import control
import numpy as np

from .errors import InputError
from .signals import CONTROL_NAMES, CONTROL_UNITS, STATE_NAMES, STATE_UNITS

__all__ = ["TimeSeries"]

_N = len(STATE_NAMES)


@dataclass(frozen=True)
class TimeSeries:
    """Time histories with named channels and units.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times [s].
    x : ndarray, shape (N, 12) or (N, 18)
        States (:data:`petrel_ctrl.signals.STATE_NAMES`, SI and radians), then the actual
        actuator positions if they were simulated (``<control>_actual``).
    u : ndarray, shape (N, 6)
        Commands (:data:`petrel_ctrl.signals.CONTROL_NAMES`, Table 3 units), each held from
        its sample to the next.

    A channel is read by name, ``ts["theta"]``: note that ``ts["u"]`` is the surge speed
    (a state) while ``ts.u`` is the array of commands.
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray

    def _extra_channels(self) -> dict[str, tuple[np.ndarray, str]]:
        """Channels beyond the states and commands, name -> (values, unit); subclasses add."""
        return {}

    @property
    def channels(self) -> dict[str, str]:
        """Every channel and its unit, in order: the states, the actual actuators (when
        simulated), the commands, then the type's own (outputs, references)."""
        ch = dict(zip(STATE_NAMES, STATE_UNITS))
        if self.x.shape[1] > _N:
            ch.update({f"{n}_actual": u for n, u in zip(CONTROL_NAMES, CONTROL_UNITS)})
        ch.update(dict(zip(CONTROL_NAMES, CONTROL_UNITS)))
        ch.update({k: unit for k, (_, unit) in self._extra_channels().items() if k not in ch})
        return ch

    def __getitem__(self, name: str) -> np.ndarray:
        """Channel ``name`` (see :attr:`channels`), shape (N,)."""
        if name in STATE_NAMES:
            return self.x[:, STATE_NAMES.index(name)]
        if name in CONTROL_NAMES:
            return self.u[:, CONTROL_NAMES.index(name)]
        if name.endswith("_actual") and name[: -len("_actual")] in CONTROL_NAMES and self.x.shape[1] > _N:
            return self.x[:, _N + CONTROL_NAMES.index(name[: -len("_actual")])]
        extra = self._extra_channels()
        if name in extra:
            return extra[name][0]
        raise KeyError(f"unknown channel {name!r}; expected one of {list(self.channels)}")

    def _labels(self) -> tuple[list[str], list[str]]:
        states = list(STATE_NAMES) + ([f"{n}_actual" for n in CONTROL_NAMES] if self.x.shape[1] > _N else [])
        outputs = states + [k for k in self._extra_channels() if k not in states and k not in CONTROL_NAMES]
        return states, outputs

    def to_response(self, title: str = "") -> control.TimeResponseData:
        """python-control's ``TimeResponseData``: the states, the commands as inputs, and as
        outputs the states followed by the type's own channels, all named."""
        states, outputs = self._labels()
        return control.TimeResponseData(
            self.t, np.array([self[n] for n in outputs]), self.x.T, self.u.T,
            output_labels=outputs, state_labels=states, input_labels=list(CONTROL_NAMES), title=title)

    def plot(self, channels: Sequence[str] = ("z", "theta", "psi"), **kwargs: Any) -> Any:
        """The named channels and the commands against time, by python-control's
        ``TimeResponseData.plot`` (which returns its ``ControlPlot``)."""
        unknown = [c for c in channels if c not in self.channels]
        if unknown:
            raise InputError(f"plot: unknown channel(s) {unknown}; expected among {list(self.channels)}")
        data = control.TimeResponseData(self.t, np.array([self[c] for c in channels]), None, self.u.T,
                                        output_labels=[f"{c} [{self.channels[c]}]" for c in channels],
                                        input_labels=[f"{n} [{u}]" for n, u in zip(CONTROL_NAMES, CONTROL_UNITS)])
        return data.plot(**kwargs)

    def save(self, path: str | Path) -> Path:
        """Write every channel to ``.csv`` (a header row "name [unit]") or ``.npz`` (arrays
        ``t`` and one per channel, with ``names`` and ``units``)."""
        path = Path(path)
        names = ["t", *self.channels]
        units = ["s", *self.channels.values()]
        data = np.column_stack([self.t] + [self[n] for n in names[1:]])
        if path.suffix == ".csv":
            header = ",".join(f"{n} [{u}]" for n, u in zip(names, units))
            np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.10g")
        elif path.suffix == ".npz":
            np.savez(path, names=np.array(names), units=np.array(units),
                     **{n: data[:, i] for i, n in enumerate(names)})
        else:
            raise InputError(f"time series file {str(path)!r}: expected a .csv or .npz name")
        return path
