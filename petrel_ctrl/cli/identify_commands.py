"""``petrel-ctrl identify``: fit parameters to steady observations."""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path

import click

from typing import TYPE_CHECKING

from .. import params
from .app import _FORCE_HELP, _PARAMS_HELP, _g, _load, _out_dir, _out_file, _stage, main

if TYPE_CHECKING:  # pragma: no cover
    from .. import identify

__all__: list[str] = []

_DEFAULT_FREE = "viscous.Z_alpha,viscous.X0,mass.z_w,viscous.N_dv"


@main.command("identify")
@click.argument("observations")
@click.option("--free", default=_DEFAULT_FREE, show_default=True,
              help="Comma-separated dotted keys to fit (viscous.*, propeller.*, mass.z_w).")
@click.option("--bound", "bound_opts", multiple=True, metavar="KEY=LO:HI",
              help="Bounds of a free parameter [its unit] (default 0.2x-5x the start); repeatable.")
@click.option("--prior", "prior_opts", multiple=True, metavar="KEY=MEAN:SIGMA",
              help="A Gaussian prior on a free parameter (the fit is then MAP; steady cases); repeatable.")
@click.option("--params", "params_file", type=click.Path(path_type=Path), help=_PARAMS_HELP)
@click.option("--loo", is_flag=True, help="Also leave-one-case-out cross-validation.")
@click.option("--out", "out_file", type=click.Path(path_type=Path), default=None,
              help="Write the fitted parameter file (TOML; a third file, never a bundled one).")
@click.option("--force", is_flag=True, help=_FORCE_HELP)
@click.option("--report", "report_dir", type=click.Path(path_type=Path), default=None,
              help="Write a report page here: estimates, residuals, correlations, the cross-validation, and the "
                   "paper's validation table of the fitted set beside R1's and B's.")
@click.option("--json", "as_json", is_flag=True, help="Print the fit as JSON.")
def identify_cmd(observations: str, free: str, bound_opts: tuple[str, ...], prior_opts: tuple[str, ...],
                 params_file: Path | None, loo: bool, out_file: Path | None, force: bool, report_dir: Path | None,
                 as_json: bool) -> None:
    """Fit the --free parameters to OBSERVATIONS (a bundled set: 'paper', or a TOML file)
    by IPOPT on the steady-motion equations, with standard errors, correlations,
    identifiability and the residuals."""
    from .. import identify, paper, report

    keys = [k.strip() for k in free.split(",") if k.strip()]
    if not keys:
        raise click.BadParameter(f"{free!r}: no key", param_hint="--free")
    bounds = _pairs(bound_opts, keys, "--bound")
    priors = _pairs(prior_opts, keys, "--prior")
    if out_file is not None:
        _out_file(out_file, (".toml",), {"--params": params_file, "OBSERVATIONS": observations}, force)
        bundled_dir = Path(str(resources.files("petrel_ctrl") / "data")).resolve()
        if out_file.resolve().parent == bundled_dir:
            raise click.BadParameter(f"{out_file}: the bundled parameter sets are not overwritten; write a new file",
                                     param_hint="--out")
    if report_dir is not None:
        _out_dir(report_dir)
    vehicle = _load(params_file)
    obs = identify.load_observations(observations)
    fits = {}
    if obs.cases:
        with _stage(f"fitting {len(keys)} parameters to {len(obs.cases)} steady case(s)"):
            fits["steady"] = identify.fit_steady(vehicle, obs, keys, bounds=bounds, priors=priors)
    if obs.series:
        with _stage(f"fitting {len(keys)} parameters to {len(obs.series)} time series (multiple shooting)"):
            fits["series"] = identify.fit_series(vehicle, obs.series, keys, bounds=bounds)
    fit = fits.get("steady", fits.get("series"))
    loo_rows = None
    if obs.cases and (loo or report_dir is not None):
        with _stage(f"leave-one-case-out: {len(obs.cases)} refits"):
            loo_rows = identify.leave_one_out(vehicle, obs, keys, bounds=bounds, priors=priors)
    text = params_file.read_text("utf-8-sig") if params_file else params.bundled_text()
    fitted_text = identify.fitted_toml(text, fit, obs)
    if out_file is not None:
        out_file.write_text(fitted_text, encoding="utf-8")
    if report_dir is not None and "steady" in fits:
        fitted = params.loads(fitted_text, "fitted")
        sets = {"R1": params.bundled("petrel"), "B": params.bundled("petrel_turn_calibrated"), "fitted": fitted}
        with _stage("the paper's validation for R1, B and the fitted set"):
            validation = {k: paper.validation_table(v, paper.run_all(v)) for k, v in sets.items()}
        start = identify.predict(vehicle, obs, keys, fit.start, fit.states)
        written = report.write_identify_report(fit, obs, report_dir, start_residuals=start, loo=loo_rows,
                                               validation=validation)
        click.echo(f"report: {report_dir / 'index.html'} ({len(written)} files)", err=True)
    if as_json:
        click.echo(json.dumps(report.jsonable({k: f.summary() for k, f in fits.items()} | {"loo": loo_rows}),
                              indent=2))
    else:
        for kind, f in fits.items():
            _print_fit(kind, f, obs)
        if loo and loo_rows:
            click.echo("  leave one case out: the case predicted by the fit without it")
            for r in loo_rows:
                if "error" in r and "model" not in r:
                    click.echo(f"    {r['left_out']}: {r['error']}")
                else:
                    click.echo(f"    {r['left_out']:<14s} {r['quantity']:<15s} observed {_g(r['observed'], 4):>8s} "
                               f"predicted {_g(r['model'], 4):>8s} ({_g(r['error_pct'], 3)} %)")
        if len(fits) == 2:
            a_, b_ = fits["steady"], fits["series"]
            for k, e1, s1, e2, s2 in zip(keys, a_.estimate, a_.std_error, b_.estimate, b_.std_error):
                click.echo(f"  steady against series, {k}: {_g(e1, 5)} and {_g(e2, 5)}, "
                           f"{_g(abs(e1 - e2) / math.hypot(s1, s2), 3)} combined sigmas apart")
    if out_file is not None:
        click.echo(f"wrote the fitted parameter set to {out_file}", err=True)


def _print_fit(kind: str, fit: identify.FitResult, obs: identify.Observations) -> None:
    from .. import identify

    click.echo(f"{kind} fit of {', '.join(fit.keys)} to '{obs.name}' ({fit.n_observations} observations): "
               f"IPOPT {fit.solver_status}; chi2 {_g(fit.chi2, 4)}, AIC {_g(fit.aic, 4)}, BIC {_g(fit.bic, 4)}")
    if fit.dof > 0:
        click.echo(f"  goodness of fit: chi2 {_g(fit.chi2, 4)} on {fit.dof} degrees of freedom, "
                   f"P(chi2 or more) = {fit.p_value:.2g}"
                   + (f" < {identify.REJECT_BELOW:g}: REJECTED: the model does not explain the data to their "
                      f"stated sigmas (model inadequacy, or sigmas too small); the standard errors are inflated "
                      f"by the Birge ratio sqrt(chi2/dof) = {_g(fit.birge_ratio, 3)} (as stated in brackets)"
                      if fit.rejected else ": the fit is consistent with the stated sigmas"))
    else:
        click.echo(f"  goodness of fit: not testable ({fit.n_observations} observations for {len(fit.keys)} "
                   "parameters: no degrees of freedom)")
    for k, s0, e, se, si in zip(fit.keys, fit.start, fit.estimate, fit.std_error, fit.std_error_inflated):
        flag = "  (at its bound)" if k in fit.at_bound else ""
        stated = f" [{_g(se, 3)}]" if fit.rejected and not math.isinf(se) else ""
        click.echo(f"  {k:<20s} {_g(e, 5):>10s} +- {('inf' if math.isinf(si) else _g(si, 3) + stated):<9s} "
                   f"(start {_g(s0, 5)}){flag}")
    for u in fit.unidentifiable:
        click.echo(f"  unidentifiable from these data: {u}")
    if len(fit.keys) > 1:
        click.echo("  correlation: " + "; ".join(
            f"{fit.keys[i]}/{fit.keys[j]} {_g(fit.correlation[i, j], 2)}"
            for i in range(len(fit.keys)) for j in range(i + 1, len(fit.keys))))
    if kind == "steady":
        click.echo(f"  {'case':<14s} {'quantity':<15s} {'observed':>9s} {'model':>9s} {'residual/sigma':>15s}")
        for r in fit.residuals:
            click.echo(f"  {r['case']:<14s} {r['quantity']:<15s} {_g(r['observed'], 4):>9s} {_g(r['model'], 4):>9s} "
                       f"{_g(r['normalised_residual'], 3):>15s}")
    else:
        for r in fit.residuals:
            click.echo(f"  {r['case']}: {r['quantity']} RMS residual {_g(r['rms_normalised_residual'], 3)} sigma "
                       f"over {r['samples']} samples")


def _pairs(opts: tuple[str, ...], keys: list[str], hint: str) -> dict[str, tuple[float, float]]:
    """KEY=A:B options as {key: (A, B)}, each key among the free ones."""
    out = {}
    for o in opts:
        key, _, rest = o.partition("=")
        a, _, b = rest.partition(":")
        try:
            va, vb = float(a), float(b)
        except ValueError:
            raise click.BadParameter(f"{o!r}: expected KEY=NUMBER:NUMBER", param_hint=hint) from None
        if key not in keys:
            raise click.BadParameter(f"{o!r}: {key!r} is not a free parameter ({', '.join(keys)})", param_hint=hint)
        if not (math.isfinite(va) and math.isfinite(vb)):
            raise click.BadParameter(f"{o!r}: expected finite numbers", param_hint=hint)
        out[key] = (va, vb)
    return out
