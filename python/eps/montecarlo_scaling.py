"""Throughput of the Monte Carlo study with 1 and with 2 workers (a benchmark, not a test):
the same study (same seed, so the same rows) on a LocalCluster of each size, alternated
round by round because this machine is shared and absolute speeds drift. Prints runs per
second for each and the ratio, and checks that both sizes wrote the same table.

    eps-montecarlo-scaling [--runs N] [--rounds R] [--case 1|2] [--master native|fmpy]
"""

from __future__ import annotations

import contextlib
import io
import statistics
import tempfile
from pathlib import Path


from eps import montecarlo
from eps.system import add_master_option
from eps.cli import RUN, group, parser


def main(argv=None):
    ap = parser(__doc__)
    group(ap, RUN).add_argument("--runs", type=int, default=40)
    group(ap, RUN).add_argument("--rounds", type=int, default=3)
    group(ap, RUN).add_argument("--case", type=int, choices=[1, 2], default=1)
    add_master_option(ap, default="native")
    args = ap.parse_args(argv)
    rates: dict[int, list[float]] = {1: [], 2: []}
    tables: dict[int, list] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.rounds):
            for w in (1, 2):
                out = Path(tmp) / f"w{w}-{k}"
                with contextlib.redirect_stdout(io.StringIO()):
                    rows, rate = montecarlo.main(["--case", str(args.case), "--runs", str(args.runs),
                                                  "--workers", str(w), "--out", str(out), "--no-progress",
                                                  "--no-plots", "--master", args.master])
                rates[w].append(rate)
                tables.setdefault(w, [{c: v for c, v in r.items() if c != "wallTime"} for r in rows])
                print(f"round {k + 1}: {w} worker{'s' if w > 1 else ''}: {rate:.3f} runs/s", flush=True)
    ratios = [b / a for a, b in zip(rates[1], rates[2])]
    print(f"Case {args.case}, {args.runs} runs per study, {args.rounds} rounds, the {args.master} master:")
    print(f"  1 worker : median {statistics.median(rates[1]):.3f} runs/s ({', '.join(f'{x:.3f}' for x in rates[1])})")
    print(f"  2 workers: median {statistics.median(rates[2]):.3f} runs/s ({', '.join(f'{x:.3f}' for x in rates[2])})")
    print(f"  ratio 2/1 by round: {', '.join(f'{x:.2f}' for x in ratios)}; median {statistics.median(ratios):.2f}")
    same = montecarlo.same
    identical = all(same(a[c], b[c]) for a, b in zip(tables[1], tables[2]) for c in a)
    print(f"  the two sizes wrote {'the same' if identical else 'DIFFERENT'} rows")
    return rates, ratios, identical


if __name__ == "__main__":
    main()
