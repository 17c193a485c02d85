"""The commands of pyproject.toml's [project.scripts], one per scenario. Each runs the
module's main(), which returns its results to the tests that call it; a command exits 0
when main() returns (an entry point would otherwise take those results for an exit
status), and with main()'s error otherwise.

An expected failure ends a command with one line on stderr, `eps-…: error: …`, naming the
file, component and variable where they are known: a bad value, file or rig (an interface
that does not match, an FMU refusing to be instantiated or initialised) with exit status 2,
as argparse's own errors; a run that failed (an FMU's error during it, an FMU that crashed
the compiled master, a bound left) with 1. `--traceback` (or EPS_TRACEBACK=1) shows the whole trace
instead. Anything else is a fault of the project's, and keeps its trace."""

import importlib
import os
import sys
from pathlib import Path


def _failure(e: BaseException) -> tuple[int, str] | None:
    """(exit status, one line) of an expected failure, or None."""
    from eps.native import Crashed
    from eps.schedules import Diverged

    try:
        from fmpy.fmi1 import FMICallException
    except ImportError:  # pragma: no cover - fmpy is a requirement
        FMICallException = ()
    if isinstance(e, FMICallException):
        notes = "; ".join(getattr(e, "__notes__", []))
        # refused before the first step (a value, a file: the rig's, 2) or during the run (1):
        # the compiled master says when (time None: before the first step); the fmpy master
        # names the call, and only instantiation and initialisation come before the steps
        function = str(getattr(e, "function", ""))
        before = getattr(e, "time", False) is None or any(
            k in function for k in ("Instantiate", "SetupExperiment", "InitializationMode"))
        return (2 if before else 1), f"{e}" + (f" ({notes})" if notes else "") + " (the FMU's messages are above)"
    if isinstance(e, (Crashed, Diverged)):
        return 1, str(e)
    if isinstance(e, (ValueError, FileNotFoundError)):
        return 2, str(e)
    return None


def _command(module: str, function: str = "main"):
    """The entry point that runs `module.function()` and exits 0, or 1 or 2 with one line."""
    def run() -> int:
        trace = "--traceback" in sys.argv[1:] or os.environ.get("EPS_TRACEBACK", "") not in ("", "0")
        sys.argv[1:] = [a for a in sys.argv[1:] if a != "--traceback"]
        try:
            getattr(importlib.import_module(module), function)()
        except Exception as e:  # noqa: BLE001 - sorted into expected failures and faults
            failure = None if trace else _failure(e)
            if failure is None:
                raise
            status, text = failure
            print(f"{Path(sys.argv[0]).name}: error: {' '.join(text.split())}", file=sys.stderr)
            return status
        return 0

    run.__doc__ = f"{module}.{function}()"
    return run


parking = _command("eps.parking")
cornering = _command("eps.cornering")
assisted_parking = _command("eps.assisted_parking")
assisted_cornering = _command("eps.assisted_cornering")
on_centre = _command("eps.on_centre")
step_response = _command("eps.eps_step_response")
front_assembly_sweep = _command("eps.front_assembly_sweep")
montecarlo = _command("eps.montecarlo")
montecarlo_scaling = _command("eps.montecarlo_scaling")
master_speed = _command("eps.master_speed")
real_time = _command("eps.real_time")
ecos = _command("eps.ecos_run")
track = _command("eps.track")
block_page = _command("eps.block_page")
calibrate = _command("eps.calibrate")
