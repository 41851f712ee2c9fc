"""The ``f16verify`` command line: thin — it parses, calls the package and prints.

Exit codes: 0 success (every required check passes), 1 a check failed, 2 usage or input error.
Expected errors print one line on stderr, never a traceback.
"""
from __future__ import annotations

import json
import math
import sys
from typing import Optional

import typer

from .errors import F16VerifyError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Verify NDI control of the F-16 pitch dynamics (Leitão 2008) and write the evidence as a report.")


@app.callback()
def _root() -> None:
    """f16verify: plant, NDI loops, stability analysis and verification report."""


def fail(message: str, code: int = 2) -> None:
    """Print a one-line error and exit."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


@app.command()
def trim(speed: float = typer.Option(150.0, help="true airspeed [m/s]"),
         altitude: float = typer.Option(5000.0, help="altitude [m]"),
         gamma: float = typer.Option(0.0, help="flight-path angle [deg]"),
         variant: str = typer.Option("sonneveldt", help="aerodynamic data variant: sonneveldt | russell"),
         as_json: bool = typer.Option(False, "--json", help="print one JSON object")) -> None:
    """Trim the aircraft in wings-level flight and print the trim point and its modes."""
    from .plant import F16, linearise, longitudinal_modes
    from .plant import trim as trim_fn
    from .plant.trim import trim_nz

    try:
        aircraft = F16(variant=variant)
        tp = trim_fn(aircraft, speed, altitude, math.radians(gamma))
        modes = longitudinal_modes(linearise(aircraft, tp))
    except (F16VerifyError, ValueError) as exc:
        fail(str(exc))
    out = {
        "speed_mps": speed, "altitude_m": altitude, "gamma_deg": gamma, "variant": variant,
        "alpha_deg": math.degrees(tp.alpha), "elevator_deg": math.degrees(tp.elevator), "throttle": tp.throttle,
        "theta_deg": math.degrees(tp.alpha + tp.gamma), "nz": trim_nz(aircraft, tp), "residual": tp.residual,
        "modes": [{"name": m.name, "wn_rad_s": m.wn, "zeta": m.zeta,
                   "poles": [[p.real, p.imag] for p in m.poles]} for m in modes],
    }
    if as_json:
        typer.echo(json.dumps(out))
        return
    typer.echo(f"trim at V = {speed:g} m/s, h = {altitude:g} m, gamma = {gamma:g} deg ({variant} data)")
    typer.echo(f"  alpha    = {out['alpha_deg']:.4f} deg")
    typer.echo(f"  elevator = {out['elevator_deg']:.4f} deg")
    typer.echo(f"  throttle = {out['throttle']:.4f}")
    typer.echo(f"  n_z      = {out['nz']:.6f}   residual {tp.residual:.2e}")
    for m in out["modes"]:
        typer.echo(f"  {m['name']:<13} wn = {m['wn_rad_s']:.4f} rad/s  zeta = {m['zeta']:.4f}")


def main() -> None:
    try:
        app()
    except F16VerifyError as exc:  # anything a command did not translate itself
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)


if __name__ == "__main__":
    main()
