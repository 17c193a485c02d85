"""The EPS test bed's Python package, in layers, each module importing only from below it
(docs/architecture.md; tests/python/test_layers.py keeps it so):

1. `eps.fmu`: the FMU files, unzipped once, their start values, `Slave` and `Reals`;
2. `eps.native` and `eps.system`: a rig description and its masters (fmpy's two schedules,
   the compiled master `eps-run`), `eps.osp_run` and `eps.ecos_run` for the other masters;
3. the rig's shared pieces: `eps.rig` (limits, assistance laws, torque sources, the
   figures and outputs the scenarios share), `eps.law` (law files), `eps.linear_plant`;
4. the scenarios: `eps.parking`, `eps.cornering`, `eps.on_centre` and their assisted
   variants, the blocks alone;
5. the studies: `eps.montecarlo` and `eps.calibrate`, the benchmarks;
6. `eps.commands`, the commands of `.venv/bin`, and `eps.block_page`.

This face only names what the package offers."""

from eps.fmu import (FMUS, ROOT, STATUS_LABELS, Reals, Slave, fmu_path, model_folders, models,
                     start_values, unzipped)

__all__ = ["FMUS", "ROOT", "STATUS_LABELS", "Reals", "Slave", "fmu_path", "model_folders", "models",
           "start_values", "unzipped"]
