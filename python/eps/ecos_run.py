"""Runs an SSP package in ecos (`ecospy`, a C++ co-simulation engine) and writes what it
recorded as JSON: the OSP family's packages (fmus/osp/<Name>.ssp), whose components carry
their step sizes (`osp:StepSizeHint`) and their share of each parameter set, which ecos
chooses by name.

ecos may end its own process on a failure in an FMU: the tests run this as a child.

    eps-ecos SSP OUT.json STOP [--parameter-set NAME]
        [--record component::variable ...] [--every N] [--base-step H]
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
import time
from pathlib import Path

from eps.cli import OUTPUT, RUN, group, parser


@contextlib.contextmanager
def own_tmpdir():
    """ecos unpacks a package or an FMU into the temporary folder and leaves it there (4 MB
    a run): TMPDIR points at a folder of its own for the block, removed after it."""
    before = os.environ.get("TMPDIR")
    with tempfile.TemporaryDirectory(prefix="ecos_run_") as scratch:
        os.environ["TMPDIR"] = scratch
        try:
            yield scratch
        finally:
            if before is None:
                del os.environ["TMPDIR"]
            else:
                os.environ["TMPDIR"] = before


def run(ssp: Path, stop: float, parameter_set: str | None = "nominal", record=(), every: int = 1,
        base_step: float = 1e-3) -> dict:
    """{"time": [...], identifier: [...], "wall": seconds}: the recorded reals after every
    `every` base steps, from t = 0 (after initialisation)."""
    from ecospy import EcosSimulation

    if not (math.isfinite(stop) and stop > 0):
        raise ValueError(f"stop {stop!r}: expected a time > 0 s")
    if every < 1:
        raise ValueError(f"every {every}: at least 1")
    with own_tmpdir():
        sim = EcosSimulation(ssp_path=str(ssp), step_size=base_step)
        try:
            if not sim.init(parameter_set=parameter_set):
                raise RuntimeError(f"ecos could not initialise {ssp} with parameter set {parameter_set!r}")
            out = {"time": [sim.get_time()], **{r: [sim.get_real(r)] for r in record}}
            steps = round(stop / base_step)
            wall = time.perf_counter()
            if not record:
                sim.step(steps)
            else:
                for k in range(1, steps + 1):
                    sim.step(1)
                    if k % every == 0:
                        out["time"].append(k * base_step)
                        for r in record:
                            out[r].append(sim.get_real(r))
            out["wall"] = time.perf_counter() - wall
            out["end"] = sim.get_time()
            sim.terminate()
        finally:
            sim.free()
        return out


def main(argv=None):
    ap = parser(__doc__)
    ap.add_argument("ssp", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("stop", type=float)
    group(ap, RUN).add_argument("--parameter-set", default="nominal")
    group(ap, OUTPUT).add_argument("--record", nargs="*", default=[])
    group(ap, OUTPUT).add_argument("--every", type=int, default=1)
    group(ap, RUN).add_argument("--base-step", type=float, default=1e-3)
    args = ap.parse_args(argv)
    r = run(args.ssp, args.stop, args.parameter_set, args.record, args.every, args.base_step)
    args.out.write_text(json.dumps(r))
    print(f"ecos: {args.ssp.name}, set {args.parameter_set}, {r['end']:.3f} s simulated in {r['wall']:.2f} s")


if __name__ == "__main__":
    main()
