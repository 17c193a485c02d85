"""The fmpy masters' schedules over a rig description (eps.system's `System`): the FMUs
opened and checked against the connections, initialised from a parameter set, and stepped
in the Gauss-Seidel or the Jacobi order; the declared limits (`Limit`, `Diverged`) and stop
condition (`Until`) both masters check. eps.system describes the rigs and runs them in
either master (`simulate`)."""

from __future__ import annotations

import operator
import time
from dataclasses import dataclass

import numpy as np

def open_slaves(system, version: int, log=None) -> dict:
    """One instance of each component's FMU (its own file where the component names one);
    `log` as eps.Slave takes it. Every connection's variables are checked to be there, with
    the right causality, before any runs."""
    from eps.fmu import Slave

    slaves = {}
    try:
        for c in system.components.values():
            slaves[c.name] = Slave(c.fmu or c.model, version, instance_name=c.name, log=log)
        check_interfaces(system, slaves)
    except BaseException:
        close(slaves)
        raise
    return slaves


def check_interfaces(system, slaves: dict):
    """Each connection joins an output of its source to an input of its target; what is
    wrong is named with the FMU's file, e.g. an FMU of one's own that lacks an input its
    place is connected to."""
    problems = []
    for c in system.connections:
        for comp, name, causality in ((c.source, c.output, "output"), (c.target, c.input, "input")):
            v = slaves[comp].vars.get(name)
            if v is None or v.causality != causality:
                has = "has none" if v is None else f"has it as {v.causality}"
                problems.append(f"{comp} ({slaves[comp].path}): '{c}' needs the {causality} '{name}'; the FMU {has}")
    if problems:
        raise ValueError(f"{system.name}: " + "; ".join(problems))


def close(slaves: dict):
    for s in slaves.values():
        s.close()


def initialise(system, slaves: dict, parameter_set: str = "nominal", extra: dict | None = None,
               param_from: dict[str, str] | None = None):
    """Initialises every FMU with its parameters from a set (and `extra`, {component:
    {name: value}}, on top). `param_from` ({"c.p": "d.q"}): c's parameter p takes d's
    variable q as read after d's initialisation (over the set's value; `extra` wins), so c
    is initialised after d."""
    params = system.parameters(parameter_set, lambda c, n: float(slaves[c].vars[n].start))
    links = [(*t.split(".", 1), *f.split(".", 1)) for t, f in (param_from or {}).items()]
    done: list[str] = []
    while len(done) < len(slaves):
        ready = [n for n in slaves if n not in done
                 and all(src in done or src == n for tgt, _, src, _ in links if tgt == n)]
        for name in ready or [n for n in slaves if n not in done]:
            values = dict(params[name])
            for tgt, p, src, q in links:
                if tgt == name:
                    values[p] = slaves[src].get(q)[0]
            slaves[name].init(**{**values, **(extra or {}).get(name, {})})
            done.append(name)


def _record_names(record: dict[str, list[str]]) -> list[str]:
    return ["time"] + [n for names in record.values() for n in names]


class _Values:
    """The latest outputs of a gauss_seidel run by (component, output), read-only, for its
    `until`."""

    __slots__ = ("_slot", "_vals")

    def __init__(self, slot: dict, vals: list):
        self._slot, self._vals = slot, vals

    def __getitem__(self, key):
        return self._vals[self._slot[key]]


def declared_dependencies(md) -> dict[str, list[str]]:
    """Each output's direct dependencies as a model description (fmpy's) declares them, by
    the standard's rule (FMI 2.0 §2.2.8, FMI 3.0 §2.4.8): an output without a
    `dependencies` attribute depends on every input, an empty one on none. An output the
    ModelStructure does not list depends on every input too (the callers' default)."""
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    return {u.variable.name: list(inputs) if u.dependencies is None else [d.name for d in u.dependencies]
            for u in md.outputs}


def gauss_seidel(system, slaves: dict, stop: float, record: dict[str, list[str]],
                 until=None, watch: dict[str, list[str]] | None = None):
    """Runs the system from t = 0 to `stop` and returns ({column: values at each base step},
    wall time). `record` names the outputs to keep, by component; `watch` others to read
    (for `until`); `until(values)` (a dict {(component, output): value}) ends the run at
    the first base step where it is true."""
    names = list(slaves)
    every = {n: system.every(n) for n in names}
    source = {(c.target, c.input): (c.source, c.output) for c in system.connections}
    needed = {n: [] for n in names}
    for c in system.connections:
        if c.output not in needed[c.source]:
            needed[c.source].append(c.output)
    for n, outs in [*record.items(), *(watch or {}).items()]:
        missing = [x for x in outs if x not in slaves[n].vars]
        if missing:
            raise ValueError(f"{n} ({slaves[n].path}): the run records {', '.join(missing)}, which the FMU lacks")
        needed[n] += [x for x in outs if x not in needed[n]]
    # direct dependencies of each output on the connected inputs, from the model description:
    # an output without a `dependencies` attribute (or not listed) depends on every input, an
    # empty one on none (FMI 2.0 §2.2.8, FMI 3.0 §2.4.8)
    deps = {}
    for n, s in slaves.items():
        inputs = [v.name for v in s.md.modelVariables if v.causality == "input"]
        declared = declared_dependencies(s.md)
        for x in needed[n]:
            listed = declared.get(x, inputs) if s.vars[x].causality == "output" else []
            deps[(n, x)] = [i for i in listed if (n, i) in source]
    # the visits: each reads outputs of one FMU after setting the inputs they depend on,
    # and sets every other input whose source has been read already (the same value as
    # just before its step). An FMU is visited when all its outputs can be read, if one
    # can; else the first with a readable output (its others wait for a later visit).
    # So an FMU whose outputs depend on others' is visited once (the adapter's get is a
    # frame exchange).
    done: set = set()
    pending = {n: [x for x in needed[n]] for n in names}
    set_early = {n: [] for n in names}
    visits = []

    def readable(n, x):
        return all(source[(n, i)] in done for i in deps[(n, x)])

    while any(pending.values()):
        full = [n for n in names if pending[n] and all(readable(n, x) for x in pending[n])]
        some = [n for n in names if any(readable(n, x) for x in pending[n])]
        if not some:
            raise ValueError(f"{system.name}: an algebraic loop through "
                             f"{sorted((n, x) for n in names for x in pending[n])}")
        n = (full or some)[0]
        outs = [x for x in pending[n] if readable(n, x)]
        new_inputs = [i for (t, i), src in source.items()
                      if t == n and i not in set_early[n] and src in done]
        set_early[n] += new_inputs
        visits.append((n, new_inputs, outs))
        done.update((n, x) for x in outs)
        pending[n] = [x for x in pending[n] if x not in outs]
    # every output read is kept in one list, each visit's in a block of it: a visit's get is
    # one slice assignment, its inputs one item-getter
    slot = {}
    for n, _, outs in visits:
        for x in outs:
            slot[(n, x)] = len(slot)
    vals = [0.0] * len(slot)

    def pick(keys):
        idx = [slot[key] for key in keys]
        return operator.itemgetter(*idx) if len(idx) > 1 else (lambda v, i=idx[0]: (v[i],))

    plan = []
    for n, ins, outs in visits:
        a = slot[(n, outs[0])]
        plan.append((every[n], slaves[n].reals(ins) if ins else None, pick([source[(n, i)] for i in ins]) if ins else None,
                     slaves[n].reals(outs), a, a + len(outs)))
    late = {n: [i for (t, i) in source if t == n and i not in set_early[n]] for n in names}
    late_plan = [(every[n], slaves[n].reals(late[n]) if late[n] else None,
                  pick([source[(n, i)] for i in late[n]]) if late[n] else None, slaves[n])
                 for n in names]
    cols = [(n, x) for n, outs in record.items() for x in outs]
    row_of = pick(cols)
    value = _Values(slot, vals)
    rows = []
    h = system.base_step
    steps = round(stop / h)
    wall = time.perf_counter()
    for k in range(steps + 1):
        for m, inputs, sources, outputs, a, b in plan:
            if k % m:
                continue
            if inputs is not None:
                inputs.set(sources(vals))
            vals[a:b] = outputs.get()
        rows.append((k * h, *row_of(vals)))
        if k == steps or (until is not None and until(value)):
            break
        for m, inputs, sources, slave in late_plan:
            if k % m:
                continue
            if inputs is not None:
                inputs.set(sources(vals))
            slave.step(m * h)
    wall = time.perf_counter() - wall
    data = np.array(rows, dtype=float)
    return {c: data[:, i] for i, c in enumerate(_record_names(record))}, wall


def jacobi(system, slaves: dict, stop: float, record: dict[str, list[str]], sample: int = 1):
    """Runs the system with libcosim's fixed-step schedule and returns ({column: values after
    every `sample` base steps}, wall time). Times are libcosim's: integer nanoseconds,
    converted to seconds; a step's size is the difference of its converted end and start."""
    names = list(slaves)
    every = {n: system.every(n) for n in names}
    outs = {n: sorted({c.output for c in system.connections if c.source == n} | set(record.get(n, [])))
            for n in names}
    out_io = {n: slaves[n].reals(outs[n]) for n in names}
    feeds = {n: [] for n in names}
    for c in system.connections:
        feeds[c.source].append((slaves[c.target].reals([c.input]), c.output))
    cache, visible = {}, {}

    def read(n):
        cache[n] = dict(zip(outs[n], out_io[n].get()))

    def transfer(n):
        visible[n] = cache[n]
        for target, x in feeds[n]:
            target.set([cache[n][x]])

    for _ in range(2):  # initial values through the feedthrough chain, as libcosim does
        for n in names:
            read(n)
            transfer(n)
    ns = round(system.base_step * 1e9)
    rows = []
    wall = time.perf_counter()
    for k in range(round(stop / system.base_step)):
        for n in names:
            if k % every[n] == 0:
                t0 = k * ns / 1e9
                t1 = (k + every[n]) * ns / 1e9
                slaves[n].step_at(t0, t1 - t0)
                read(n)
        for n in names:
            if (k + 1) % every[n] == 0:
                transfer(n)
        if (k + 1) % sample == 0:
            rows.append([(k + 1) * ns / 1e9] + [visible[n][x] for n, xs in record.items() for x in xs])
    wall = time.perf_counter() - wall
    data = np.array(rows, dtype=float)
    return {c: data[:, i] for i, c in enumerate(_record_names(record))}, wall


# ---- limits and the stop condition ---------------------------------------------------------


class Diverged(RuntimeError):
    """A run left the bounds it was given (a `Limit`) at `time`."""

    def __init__(self, time: float, message: str):
        super().__init__(message)
        self.time = time


@dataclass(frozen=True)
class Limit:
    """A bound on |signal| or, with `minus`, on |signal − minus|; signals are (component,
    output). `name` is what `Diverged` calls it."""
    name: str
    signal: tuple[str, str]
    bound: float
    minus: tuple[str, str] | None = None

    def value(self, v) -> float:
        return v[self.signal] - (v[self.minus] if self.minus else 0.0)

    def expression(self) -> str:
        a = ".".join(self.signal)
        return f"{a}-{'.'.join(self.minus)}" if self.minus else a


def diverged(t: float, name: str, bound: float, value: float) -> Diverged:
    """Diverged at time t: the signal `name` at `value`, outside ±bound."""
    return Diverged(t, f"t = {t:.3f} s: {name} = {value:.4g}, outside ±{bound:g}")


@dataclass(frozen=True)
class Until:
    """Ends a run at the first base step where the signal (component, output) is at least
    `at_least`."""
    signal: tuple[str, str]
    at_least: float


def _watched(limits, until) -> dict[str, list[str]]:
    """The outputs the limits and the stop condition read, by component, in their order."""
    watch: dict[str, list[str]] = {}
    signals = [s for lim in limits for s in (lim.signal, lim.minus) if s] + ([until.signal] if until else [])
    for c, x in signals:
        if x not in watch.setdefault(c, []):
            watch[c].append(x)
    return watch
