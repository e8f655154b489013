"""The package's layering holds: each module imports only from layers below it (an ast
walk of every import, including those inside functions), and every public name is
documented and exported; and no module or function outgrows issue 35's sizes."""

from __future__ import annotations

import ast
import importlib
import inspect
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[2] / "petrel_ctrl"

#: bottom to top; a module may import from any earlier layer, never from its own or a later
LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors", "frames", "diskcache"),
    ("signals", "validate", "codegen"),
    ("params.fields", "timeseries"),
    ("params.vehicle",),
    ("params.loading",),
    ("params",),
    ("mass", "hydrodynamics", "actuators"),
    ("model",),
    ("simulate", "trim.point"),
    ("trim.solver",),
    ("trim.kinds",),
    ("trim.families",),
    ("trim",),
    ("linearization", "envelope", "paper", "scenario"),
    ("request",),
    ("identify.observations",),
    ("identify.steady",),
    ("identify.fit",),
    ("identify.series", "identify.output"),
    ("identify.coverage",),
    ("identify",),
    ("analysis.modal",),
    ("analysis.reachability", "analysis.channels", "analysis.validity"),
    ("analysis",),
    ("control.interface",),
    ("flight",),
    ("control.pid",),
    ("control.tuning.loop",),
    ("control.tuning.design",),
    ("control.tuning",),
    ("control.autopilot.settings", "control.autopilot.topology", "control.mpc.model"),
    ("control.autopilot.cruise", "control.autopilot.glide"),
    ("control.autopilot",),
    ("control.mpc.active_set", "control.mpc.status", "control.mpc.settings", "control.mpc.dense_qp"),
    ("control.mpc.qp", "control.mpc.estimator"),
    ("control.mpc.supervisor",),
    ("control.mpc",),
    ("control",),
    ("loops.lti", "loops.margins"),
    ("loops.sensitivity",),
    ("loops.frequency", "loops.bias"),
    ("autopilots", "closed_loop", "campaign.store", "campaign.executors"),
    ("loops.checks",),
    ("kinds.base", "kinds.mpc_checks"),
    ("kinds.pid", "kinds.mpc", "kinds.lqi"),
    ("kinds",),
    ("export.design",),
    ("export.lqi",),
    ("export.library",),
    ("export.sil",),
    ("export",),
    ("campaign.options",),
    ("campaign.spec", "loops.designs"),
    ("loops.review",),
    ("loops",),
    ("campaign.cases",),
    ("campaign.runner",),
    ("campaign.screen",),
    ("campaign.engine",),
    ("robust.designset",),
    ("robust.loop",),
    ("robust.worstcase", "robust.pidtune", "robust.schedule"),
    ("robust",),
    ("mission.spec", "mission.guidance", "mission.navigation", "mission.energy"),
    ("mission.design", "mission.guard"),
    ("mission.supervisor", "mission.planner"),
    ("mission.run",),
    ("mission",),
    ("mpc_sweep", "plotting.common"),
    ("plotting.time_histories", "plotting.maps", "plotting.design", "plotting.loops", "plotting.campaign",
     "plotting.identify", "plotting.mission", "plotting.robust"),
    ("plotting",),
    ("report",),
    ("stability_report.context",),
    ("stability_report.sections", "stability_report.verdict"),
    ("stability_report.document",),
    ("stability_report", "campaign.report"),
    ("campaign",),
    ("cli.app",),
    ("cli.sim_commands", "cli.trim_commands", "cli.campaign_commands", "cli.review_commands",
     "cli.identify_commands", "cli.mission_commands", "cli.export_commands"),
    ("cli",),
    ("__main__",),
)
_RANK = {m: i for i, layer in enumerate(LAYERS) for m in layer}


def _module(path: Path) -> str:
    """Dotted name below petrel_ctrl; a sub-package's __init__ is the package itself."""
    parts = path.relative_to(PKG).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """The petrel_ctrl modules a file imports (relative imports resolved; ``from .pkg
    import name`` counts both the package and, where it is one, the submodule)."""
    mod = _module(path).split(".")
    pkg = mod if path.name == "__init__.py" else mod[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text("utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            base = pkg[: len(pkg) - (node.level - 1)]
            target = base + (node.module.split(".") if node.module else [])
            if target and node.module:  # ``from . import sub`` imports sub, not the package
                out.add(".".join(target))
            out |= {".".join(target + [a.name]) for a in node.names if ".".join(target + [a.name]) in _RANK}
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("petrel_ctrl."):
            out.add(node.module.removeprefix("petrel_ctrl."))
        elif isinstance(node, ast.Import):
            out |= {a.name.removeprefix("petrel_ctrl.") for a in node.names if a.name.startswith("petrel_ctrl.")}
    return out


MODULES = sorted(p for p in PKG.rglob("*.py") if p != PKG / "__init__.py")


def test_every_module_has_a_layer():
    assert {_module(p) for p in MODULES} == set(_RANK)


@pytest.mark.parametrize("path", MODULES, ids=_module)
def test_imports_point_down(path):
    me = _module(path)
    for dep in _imports(path):
        assert dep in _RANK, f"{me} imports {dep}, which has no layer"
        assert _RANK[dep] < _RANK[me], f"{me} (layer {_RANK[me]}) imports {dep} (layer {_RANK[dep]})"


@pytest.mark.parametrize("path", MODULES, ids=_module)
def test_public_names_are_exported_and_documented(path):
    name = "petrel_ctrl." + _module(path)
    if name.endswith("__main__"):
        return  # importing it runs the command line
    mod = importlib.import_module(name)
    assert mod.__doc__ and mod.__doc__.strip(), f"{name} has no module docstring"
    public = {n for n, obj in vars(mod).items() if not n.startswith("_") and (inspect.isfunction(obj)
              or inspect.isclass(obj)) and getattr(obj, "__module__", "") == name}
    if name.endswith(".cli") or ".cli." in name:
        return  # its public name is main(), its commands are click's
    exported = set(getattr(mod, "__all__", ()))
    assert public <= exported, f"{name}: public but not in __all__: {sorted(public - exported)}"
    for n in exported:
        obj = getattr(mod, n)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            assert obj.__doc__ and obj.__doc__.strip(), f"{name}.{n} has no docstring"


#: issue 35's sizes: a module one can read in a sitting, a function one can hold in the head
MODULE_LINES, FUNCTION_LINES = 450, 80


@pytest.mark.parametrize("path", MODULES, ids=_module)
def test_modules_and_functions_stay_small(path):
    text = path.read_text()
    assert len(text.splitlines()) <= MODULE_LINES, f"{_module(path)}: {len(text.splitlines())} lines"
    long = [(n.name, n.end_lineno - n.lineno + 1) for n in ast.walk(ast.parse(text))
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)) and n.end_lineno - n.lineno + 1 > FUNCTION_LINES]
    assert not long, f"{_module(path)}: functions over {FUNCTION_LINES} lines: {long}"
