"""The commands of pyproject.toml's [project.scripts], one per scenario. Each runs the
module's main(), which returns its results to the tests that call it; a command exits 0
when main() returns (an entry point would otherwise take those results for an exit
status), and with main()'s error otherwise."""

import importlib


def _main(module: str, function: str = "main") -> int:
    getattr(importlib.import_module(module), function)()
    return 0


def parking() -> int:
    """`eps-parking`: eps.parking.main()."""
    return _main("eps.parking")


def cornering() -> int:
    """`eps-cornering`: eps.cornering.main()."""
    return _main("eps.cornering")


def assisted_parking() -> int:
    """`eps-assisted-parking`: eps.assisted_parking.main()."""
    return _main("eps.assisted_parking")


def assisted_cornering() -> int:
    """`eps-assisted-cornering`: eps.assisted_cornering.main()."""
    return _main("eps.assisted_cornering")


def on_centre() -> int:
    """`eps-on-centre`: eps.on_centre.main()."""
    return _main("eps.on_centre")


def step_response() -> int:
    """`eps-step-response`: eps.eps_step_response.main()."""
    return _main("eps.eps_step_response")


def front_assembly_sweep() -> int:
    """`eps-front-assembly-sweep`: eps.front_assembly_sweep.main()."""
    return _main("eps.front_assembly_sweep")


def montecarlo() -> int:
    """`eps-montecarlo`: eps.montecarlo.main()."""
    return _main("eps.montecarlo")


def montecarlo_scaling() -> int:
    """`eps-montecarlo-scaling`: eps.montecarlo_scaling.main()."""
    return _main("eps.montecarlo_scaling")


def master_speed() -> int:
    """`eps-master-speed`: eps.master_speed.main()."""
    return _main("eps.master_speed")


def ecos() -> int:
    """`eps-ecos`: eps.ecos_run.main()."""
    return _main("eps.ecos_run")


def track() -> int:
    """`eps-track`: eps.track.main()."""
    return _main("eps.track")


def block_page() -> int:
    """`eps-block-page`: eps.block_page_main()."""
    return _main("eps", "block_page_main")
