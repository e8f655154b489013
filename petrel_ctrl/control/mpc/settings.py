"""The MPC's solver settings: OSQP's options as a frozen, checked record
(:class:`OSQPSettings`, read wherever OSQP's keyword arguments are, as a mapping), the
cruise and glide settings with the measurements that chose them, and the slack variables'
unit.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from ...errors import InputError
from ...validate import finite_real, integer_in, positive

__all__ = ["OSQPSettings", "OSQP_SETTINGS", "OSQP_SETTINGS_GLIDE", "SLACK_UNIT", "SLACK_UNIT_GLIDE"]


@dataclass(frozen=True, kw_only=True)
class OSQPSettings(Mapping):
    """OSQP's settings for the MPC's QP (its keyword names; the defaults are the cruise
    MPC's, :data:`OSQP_SETTINGS`).  A read-only mapping, so ``osqp.setup(..., **s)`` and
    ``dict(s, max_iter=2)`` work; :meth:`of` builds one from a mapping and names any key
    OSQP's MPC use does not know."""

    eps_abs: float = 3e-6
    eps_rel: float = 3e-6
    polishing: bool = False
    scaling: int = 1
    max_iter: int = 4000
    check_termination: int = 10
    verbose: bool = False
    warm_starting: bool = True
    adaptive_rho: bool = True
    adaptive_rho_tolerance: float = 2.0
    check_dualgap: bool = False
    # None: OSQP's own default (left out of the mapping, so never passed)
    rho: float | None = None
    sigma: float | None = None
    alpha: float | None = None
    time_limit: float | None = None

    def __post_init__(self) -> None:
        for name in ("eps_abs", "eps_rel", "rho", "sigma"):
            if getattr(self, name) is not None or name.startswith("eps"):
                positive(f"OSQPSettings.{name}", getattr(self, name))
        if self.alpha is not None:
            finite_real("OSQPSettings.alpha", self.alpha, lo=0.0, hi=2.0, lo_open=True, hi_open=True)
        if self.time_limit is not None:
            finite_real("OSQPSettings.time_limit", self.time_limit, lo=0.0, unit="s")
        finite_real("OSQPSettings.adaptive_rho_tolerance", self.adaptive_rho_tolerance, lo=1.0)
        integer_in("OSQPSettings.scaling", self.scaling, 0, 100)
        integer_in("OSQPSettings.max_iter", self.max_iter, 1, 10**8)
        integer_in("OSQPSettings.check_termination", self.check_termination, 0, 10**8)
        for name in ("polishing", "verbose", "warm_starting", "adaptive_rho", "check_dualgap"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"OSQPSettings.{name} = {getattr(self, name)!r}: expected True or False")

    @classmethod
    def of(cls, settings: Mapping[str, Any]) -> OSQPSettings:
        """The settings of a mapping of OSQP keyword arguments (an ``OSQPSettings`` as it is);
        an :class:`InputError` names an unknown key and the known ones."""
        if isinstance(settings, OSQPSettings):
            return settings
        if not isinstance(settings, Mapping):
            raise InputError(f"MPC solver settings = {settings!r}: expected a mapping of OSQP settings")
        known = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(settings) - set(known))
        if unknown:
            raise InputError(f"MPC solver settings: unknown key(s) {unknown}; expected among {known}")
        return cls(**settings)

    def __getitem__(self, key: str) -> Any:
        if key not in self._names():
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self) -> Iterator[str]:
        return iter(self._names())

    def __len__(self) -> int:
        return len(self._names())

    def _names(self) -> tuple[str, ...]:
        """The settings given to OSQP: every field but those left at None."""
        return tuple(f.name for f in dataclasses.fields(self) if getattr(self, f.name) is not None)


#: OSQP settings (see the module docstring for why these tolerances).
# Measured on the 1201 QPs of 120 s of the cruise depth-and-heading run (horizon 40), each
# against Clarabel at 1e-10 (largest applied-input error as a fraction of its range; median
# and mean solve; QPs not solved), with the slacks in SLACK_UNIT:
#   OSQP's default Ruiz scaling (10 passes), polished, 3e-6: 7.2e-4, 1.54 / 4.27 ms, 2
#   the same unpolished:                                      5.0e-4, 0.82 / 3.43 ms, 1
#   1 scaling pass, unpolished, 3e-6 (these settings):        5.1e-4, 1.32 / 2.45 ms, 0
#   1 scaling pass, unpolished, 1e-5:                         1.3e-3 (over the 1e-3 target)
# The variables are already scaled to O(1) (mpc_model); more Ruiz passes slowed ADMM when
# the pitch bound is active (a 20 m depth step rides it for ~8 s): the mean, and the
# 95th percentile (6.5 against 14 ms), matter more to a closed loop than the median.
# Polishing cost ~0.7 ms a solve and bought no accuracy that the target needs.
# On the constrained steps of the robust_cruise campaign (5 MPC runs of 300 s, ~430 QPs
# past the unconstrained shortcut, ADMM iterations summed): primal warm start, OSQP's
# default adaptive-rho tolerance 5: 208k; with the duals shifted too: 186k; and rho
# re-tuned whenever the residuals' ratio is off by 2 (not 5): 156k, each solved.  On 3
# robust_glide runs (5747 QPs) the tolerance of 2 left 0 unsolved against 4.  Re-tuning
# every 10 iterations (151k) cost more in factorisations than it saved; 4 scaling passes
# doubled the iterations.
# OSQP 1.x also stops only when its duality gap is below the tolerance (check_dualgap), a
# third test on top of the primal and dual residuals that the accuracy target does not
# need.  Without it, on 8 robust_cruise MPC runs (470 QPs past the shortcut) against
# Clarabel at 1e-10: ADMM iterations 172k -> 143k, largest applied-input error 1.3e-3 ->
# 8.8e-4 of the range (99th percentile 5.3e-4 -> 6.8e-4), none unsolved either way; on 3
# robust_glide runs (5750 QPs, the glide settings below) 783k -> 477k iterations and 40 %
# less solve time, none unsolved, largest error 1.2e-3 -> 1.5e-3 (99th percentile 1.2e-4
# -> 4.2e-4); every run's depth and heading RMS the same to 1e-4 relative.
# Testing for termination every 10 iterations instead of 5: on the same 8 cruise runs 2.4 %
# more iterations and 12 % less solve time (the tests cost more than the iterations they
# save), largest applied-input error 9.6e-4 of the range; on the glide runs a wash (+4 %
# iterations, -2 % time), so the glide keeps 5.
OSQP_SETTINGS = OSQPSettings()
#: The glide MPC's: OSQP's default Ruiz scaling, polished, unit slacks.  Measured on the
#: glide sawtooth: with the cruise settings (one pass, slack unit 0.2) 52 of 2401 QPs in
#: 1200 s went unsolved, 31 steps on the hold, 4.1 m past the yo band's bottom; with these,
#: 1 of 4801 in 2400 s, 2.0 m (unpolished: 10, 2.3 m).  At its 0.5 s sample the polish is
#: cheap.
OSQP_SETTINGS_GLIDE = OSQPSettings(scaling=10, polishing=True, check_termination=5)
SLACK_UNIT_GLIDE = 1.0


# The QP carries the slacks as s = SLACK_UNIT s' (a column scaling: each row keeps its
# value and its multiplier; penalties stay per unit of the true slack).  Measured (horizon
# 40; ADMM iterations a solve; solve time of the 1201 QPs of 120 s of cruise depth+heading;
# QPs unsolved in 20 s of recovery from 10 m past a soft depth bound):
#   unit 1:    quiet cruise 134, depth step 208, 4.0 s of solves; recovery 392, 1 unsolved
#   unit 0.2:  2.7 s of solves; riding a depth bound 87 (1: 142); recovery 745, 1 unsolved
#   unit 0.05: quiet cruise 44, depth step 90, 2.2 s; recovery 1361, 15 unsolved
# Small units speed the usual case (slacks at zero) and slow the rare one (a bound
# already violated); 0.2 takes most of the first and little of the second.
SLACK_UNIT = 0.2  # the cruise MPC's (the glide MPC's: SLACK_UNIT_GLIDE)
