"""Runs an OspSystemStructure.xml or an SSP package in OSP libcosim (libcosimpy) and writes the recorded
outputs as JSON: {"names": [...], "rows": [[time, values...], ...]}, one row every
`sample` base steps (the values after that step).

libcosim ends its own process on some failures: run this as a child process.

    python -m eps.osp_run OSP_XML|SSP OUT_JSON STOP SAMPLE RECORD_JSON

RECORD_JSON is {"simulator": ["output", ...], ...}.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path


def main(xml: Path, out: Path, stop: float, sample: int, record: dict[str, list[str]]):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    # an SSP package (the OSP family's, fmus/osp/<Name>.ssp) or an OspSystemStructure.xml
    ex = (CosimExecution.from_ssp_file(str(xml)) if xml.suffix == ".ssp"
          else CosimExecution.from_osp_config_file(str(xml)))
    index = {info.name.decode(): info.index for info in ex.slave_infos()}
    refs = {}
    for sim, names in record.items():
        if sim not in index:
            raise SystemExit(f"{xml}: no simulator '{sim}' (there are {', '.join(index)})")
        vars_ = {v.name.decode(): v.reference for v in ex.slave_variables(index[sim])}
        missing = [n for n in names if n not in vars_]
        if missing:
            raise SystemExit(f"{xml}: {sim} has no variable {', '.join(missing)}")
        refs[sim] = [vars_[n] for n in names]
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    status = ex.status()
    base = status.current_time  # ns, the start
    step_ns = None
    rows = []
    wall = time.perf_counter()
    k = 0
    while True:
        if not ex.step(step_count=sample):
            raise SystemExit(f"libcosim step {k} failed")
        k += sample
        t = ex.status().current_time
        if step_ns is None:
            step_ns = (t - base) // sample
        row = [t * 1e-9]
        for sim in record:
            row += obs.last_real_values(index[sim], refs[sim])
        rows.append(row)
        if t * 1e-9 >= stop - 0.5 * step_ns * 1e-9:
            break
    wall = time.perf_counter() - wall
    names = ["time"] + [n for sim in record for n in record[sim]]
    out.write_text(json.dumps({"names": names, "rows": rows, "wall": wall}))


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), json.loads(sys.argv[5]))
