"""The commands of pyproject.toml's [project.scripts], one per scenario. Each runs the
module's main(), which returns its results to the tests that call it; a command exits 0
when main() returns (an entry point would otherwise take those results for an exit
status), and with main()'s error otherwise."""

import importlib


def _command(module: str, function: str = "main"):
    """The entry point that runs `module.function()` and exits 0."""
    def run() -> int:
        getattr(importlib.import_module(module), function)()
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
