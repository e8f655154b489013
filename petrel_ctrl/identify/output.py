"""A fitted parameter set written as a parameter file: the starting file's text with each
fitted value, its source (what it was identified from, with its standard error) and its
calibration targets replaced, so the file stays the user's, comments and all."""

from __future__ import annotations

import json
import re

from ..errors import InputError
from .fit import FitResult
from .observations import Observations

__all__ = ["fitted_toml", "PAPER_QUANTITY"]

#: observed quantity -> the validation table's names for it (the paper's words)
PAPER_QUANTITY = {"speed": ("speed", "max forward speed", "resultant speed"),
                  "turn_diameter": ("turning diameter", "helix diameter"), "pitch_deg": ("pitch",),
                  "attack_deg": ("attack angle",), "path_angle_deg": ("glide path angle",),
                  "vertical_speed": ("vertical speed",), "roll_deg": ("roll",)}


def _targets(obs: Observations) -> list[str]:
    """The validation-table keys ("<case>/<quantity>") the fit used, where the cases are the
    paper's (so the report calls them calibration targets, not predictions)."""
    from ..paper import PUBLISHED
    published = {f"{c}/{q}" for c, q, _, _ in PUBLISHED}
    out = []
    for c in obs.cases:
        for q, _, _ in c.observed:
            out += [f"{c.name}/{w}" for w in PAPER_QUANTITY.get(q, ()) if f"{c.name}/{w}" in published]
    return out


def fitted_toml(text: str, fit: FitResult, obs: Observations, name_suffix: str = " (fitted)") -> str:
    """The parameter file ``text`` with ``fit``'s estimates (see the module docstring); its
    name gets ``name_suffix`` and a header says it is a fitted set, not a bundled reading."""
    targets = _targets(obs)
    out = text
    for key, est, se, start in zip(fit.keys, fit.estimate, fit.std_error_inflated, fit.start):
        section, _, field_name = key.partition(".")
        m = re.search(rf"^\[{re.escape(section)}\][ \t]*$", out, flags=re.M)
        if m is None:
            raise InputError(f"fitted_toml: no [{section}] table in the parameter file")
        end = re.search(r"^\[", out[m.end():], flags=re.M)
        a, b = m.end(), m.end() + (end.start() if end else len(out) - m.end())
        body = out[a:b]
        line = re.search(rf"^{re.escape(field_name)}[ \t]*=[ \t]*\{{.*\}}[ \t]*$", body, flags=re.M)
        if line is None:
            raise InputError(f"fitted_toml: no '{field_name} = {{ value = ... }}' line in [{section}]")
        unit = re.search(r'unit\s*=\s*"([^"]*)"', line.group(0))
        se_txt = "unidentifiable" if se == float("inf") else f"+- {se:.3g}"
        gof = (f"; fit rejected, P = {fit.p_value:.2g}: error inflated by sqrt(chi2/dof) = {fit.birge_ratio:.3g}"
               if fit.rejected else "")
        src = (f"identified by petrel-ctrl identify from '{obs.name}' ({fit.n_observations} observations, "
               f"chi2 {fit.chi2:.3g} on {fit.dof} dof{gof}): {est:.6g} {se_txt} (start {start:.6g})")
        src = src.replace('"', "'").replace("\\", "/")  # a TOML basic string: no quote or escape inside
        new = (f'{field_name} = {{ value = {est:.10g}, unit = "{unit.group(1) if unit else ""}", '
               f'source = "{src}", identified = true, targets = {json.dumps(targets)} }}')
        body = body[: line.start()] + new + body[line.end():]
        out = out[:a] + body + out[b:]
    out = re.sub(r'^name\s*=\s*"([^"]*)"', lambda mm: f'name = "{mm.group(1)}{name_suffix}"', out, count=1, flags=re.M)
    header = (f"# A FITTED parameter set (petrel-ctrl identify, observations '{obs.name}', free "
              f"{', '.join(fit.keys)}), not a bundled reading.\n")
    return header + out
