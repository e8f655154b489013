"""Robust design: the plants a design must hold on (:mod:`.designset`), the worst case of any
controller kind over them and the robust stability margin over their box
(:mod:`.worstcase`), and PID gains tuned for every member at once (:mod:`.pidtune`, each
loop evaluated on every member by :mod:`.loop`), and the cruise gain schedule judged across
the speed envelope (:mod:`.schedule`).

Every kind is analysed through the registry (:mod:`petrel_ctrl.kinds`); units are SI.
"""

from __future__ import annotations

from .designset import DesignSet, Member, box_plant, design_set
from .worstcase import RobustReview, StabilityMargin, robust_review, stability_margin

__all__ = ["DesignSet", "Member", "design_set", "box_plant", "RobustReview", "StabilityMargin", "robust_review",
           "stability_margin"]
