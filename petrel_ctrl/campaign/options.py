"""The controller options of a campaign file: the ``[gains]`` a kind is flown with instead
of its nominal design, and the ``[sil]`` export folders whose generated C is flown instead
of the Python controller (each checked against every scenario of the campaign at load)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import CampaignError, ExportError, InputError
from ..export import check_request, read_manifest, sources_hash

__all__ = ["parse_gains", "parse_sil"]


def parse_gains(origin: str, table: Any, controllers: list, scenarios: list, path: Any) -> tuple[tuple[str, Any], ...]:
    """The ``[gains]`` table: controller -> a gains file, or its JSON object as a string;
    each for a controller of the campaign, of its scenarios' mode and pitch bound."""
    import json

    from ..control.autopilot import gains_from_dict, load_gains
    from ..errors import GainsError

    if not isinstance(table, dict):
        raise CampaignError(f"{origin}: [gains] = {table!r}: expected a table, e.g. pid = \"gains.json\"")
    out = []
    for ctrl, v in table.items():
        if ctrl not in controllers:
            raise CampaignError(f"{origin}: gains.{ctrl}: not one of the campaign's controllers {list(controllers)}")
        if not isinstance(v, str):
            raise CampaignError(f"{origin}: gains.{ctrl} = {v!r}: expected a gains file's name or its JSON text")
        try:
            if v.lstrip().startswith("{"):
                g = gains_from_dict(json.loads(v), f"gains.{ctrl}")
            else:
                g = load_gains(path(v, f"gains.{ctrl}", ()))
        except (GainsError, json.JSONDecodeError) as exc:
            raise CampaignError(f"{origin}: gains.{ctrl}: {exc}") from None
        for sv in scenarios:
            sc = sv.scenario
            if g.mode != sc.mode:
                raise CampaignError(f"{origin}: gains.{ctrl} are {g.mode} gains; scenario {sc.name!r} is {sc.mode}")
            if sc.mode == "cruise" and g.settings.theta_max_deg != sc.pitch_bound_deg:
                raise CampaignError(f"{origin}: gains.{ctrl}: settings.theta_max_deg = {g.settings.theta_max_deg:g} "
                                    f"deg; scenario {sc.name!r} flies every controller under {sc.pitch_bound_deg:g} "
                                    "deg ([limits] pitch_max_deg)")
        out.append((ctrl, g))
    return tuple(out)


def parse_sil(origin: str, table: Any, controllers: list, scenarios: list, path: Any) -> tuple[tuple[str, str], ...]:
    """The ``[sil]`` table: controller -> ``{folder, sources_sha256}``, an export of that
    kind whose sources still have that hash, built for every scenario's mode, sample time,
    glide band and pitch bound."""
    if not isinstance(table, dict):
        raise CampaignError(f"{origin}: [sil] = {table!r}: expected a table, e.g. pid = {{folder = \"exp\", ...}}")
    out = []
    for ctrl, v in table.items():
        where = f"{origin}: sil.{ctrl}"
        if ctrl not in controllers:
            raise CampaignError(f"{where}: not one of the campaign's controllers {list(controllers)}")
        if not isinstance(v, dict) or set(v) != {"folder", "sources_sha256"} or not all(isinstance(x, str) for x in v.values()):
            raise CampaignError(f"{where} = {v!r}: expected {{folder = \"DIR\", sources_sha256 = \"HEX\"}}")
        folder = path(v["folder"], f"sil.{ctrl}.folder", ())
        try:
            m = read_manifest(Path(folder))
        except ExportError as exc:
            raise CampaignError(f"{where}: {exc}") from None
        if m.get("kind") != ctrl:
            raise CampaignError(f"{where}: {folder} is a {m.get('kind')!r} export, not {ctrl}")
        if sources_hash(Path(folder)) != v["sources_sha256"]:
            raise CampaignError(f"{where}: the export in {folder} has changed since the campaign was started (its "
                                "sources' SHA-256 differs): export it again into a new folder, or start a new campaign")
        for sv in scenarios:
            try:
                check_request(m, sv.scenario, where=f"scenario {sv.scenario.name!r}")
            except InputError as exc:
                raise CampaignError(f"{where}: {exc}") from None
        out.append((ctrl, folder))
    return tuple(out)
