"""Command-line interface (thin: all work is in the library)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer

from takeover.errors import TakeoverError

try:  # typer vendors click from 0.2x on
    from typer._click.exceptions import ClickException, NoArgsIsHelpError
except ImportError:  # pragma: no cover
    from click.exceptions import ClickException, NoArgsIsHelpError
Abort = typer.Abort

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Safe automation-to-driver takeover: simulate, replay, study, reproduce.")


@app.callback()
def _root() -> None:
    """Safe automation-to-driver takeover: simulate, replay, study, reproduce."""


@app.command()
def simulate(
    task: str = typer.Option(..., help="A, B, straight, or a scenario .toml file"),
    strategy: str = typer.Option("automation", help="takeover strategy"),
    out: Path = typer.Option(..., help="output directory"),
    seed: int = typer.Option(0, help="random seed"),
    duration: Optional[float] = typer.Option(None, help="simulated time [s] (default: scenario's)"),
    config: Optional[Path] = typer.Option(None, help="simulation config TOML"),
    plot: bool = typer.Option(False, "--plot", help="also write trace.png"),
) -> None:
    """Simulate one trial; write trace.parquet and metrics.json (and trace.png)."""
    from takeover.sim.run import run_simulate

    summary = run_simulate(task=task, strategy=strategy, out=out, seed=seed, duration=duration,
                           config=config, plot=plot)
    typer.echo(summary)


def main(argv: list[str] | None = None) -> int:
    """Entry point: one-line errors with exit code 2, never a traceback."""
    try:
        rc = app(args=argv, standalone_mode=False)
    except TakeoverError as e:
        typer.echo(f"error: {e}", err=True)
        return 2
    except NoArgsIsHelpError:  # typer has printed the help already
        return 0
    except Abort:
        typer.echo("error: aborted", err=True)
        return 130
    except ClickException as e:
        msg = e.format_message().splitlines()[0] if e.format_message() else type(e).__name__
        hint = f" (see 'takeover {e.ctx.info_name} --help')" if getattr(e, "ctx", None) and e.ctx.parent else ""
        typer.echo(f"error: {msg}{hint}", err=True)
        return 2
    except KeyboardInterrupt:
        typer.echo("error: interrupted", err=True)
        return 130
    return rc if isinstance(rc, int) else 0


if __name__ == "__main__":
    sys.exit(main())
