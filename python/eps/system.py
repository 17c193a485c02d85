"""One description of a rig, `systems/<name>.toml` (its FMUs, their rates, the connections
and the parameter sets), and the two fmpy masters that run it:

* `gauss_seidel`: at each base step the outputs are brought up to date in the order of
  their direct dependencies (an output that depends on an input is read after that input
  is set from its source), then every FMU that is due steps. A component's inputs are set
  and its outputs read only at its own communication points, so a slow FMU's outputs are
  held between them.
* `jacobi`: OSP libcosim's fixed-step algorithm. Every FMU that is due steps from the
  inputs it has; then the outputs of each FMU that has just completed a step are passed
  on. An output is seen one step of its source later than with `gauss_seidel`.

`simulate` runs a system in either master: these (`master="fmpy"`) or the compiled one
(`master="native"`: `eps-run`, through `eps.native`), which builds the same plans and
gives the same numbers bit for bit, at the FMUs' own speed. Limits and the stop
condition are declared (`Limit`, `Until`), so that both masters check them alike.

The packaging command (`cargo run --release --bin package`) writes the SSP package and
the OSP system structure from the same file, so the three cannot drift apart.
"""

from __future__ import annotations

import itertools
import math
import operator
import time
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from eps.fmu import ROOT

SYSTEMS = ROOT / "systems"
# the masters `simulate` runs a system in
MASTERS = ("fmpy", "native")


@dataclass(frozen=True)
class Connection:
    source: str
    output: str
    target: str
    input: str

    @staticmethod
    def parse(text: str) -> "Connection":
        src, arrow, dst = text.partition("->")
        a, _, x = src.strip().partition(".")
        b, _, y = dst.strip().partition(".")
        if not (arrow and a and x and b and y):
            raise ValueError(f"connection '{text}': expected 'source.output -> target.input'")
        return Connection(a, x, b, y)

    def __str__(self) -> str:
        return f"{self.source}.{self.output} -> {self.target}.{self.input}"


@dataclass(frozen=True)
class Component:
    name: str
    model: str
    step: float
    # an FMU file of one's own in this component's place (System.variant's `fmus`,
    # docs/swap_a_block.md); None: the project's fmus/fmi{2,3}/<model>.fmu
    fmu: Path | None = None


@dataclass(frozen=True)
class System:
    name: str
    description: str
    base_step: float
    stop_time: float
    components: dict[str, Component]
    connections: tuple[Connection, ...]
    parameter_sets: dict[str, dict]

    @staticmethod
    def load(name_or_path: str | Path) -> "System":
        path = Path(name_or_path)
        if not path.suffix:
            path = SYSTEMS / f"{name_or_path}.toml"
        d = tomllib.loads(path.read_text())
        comps = {c["name"]: Component(c["name"], c["model"], float(c["step"])) for c in d["components"]}
        sys_ = System(d["name"], d.get("description", ""), float(d["baseStep"]), float(d["stopTime"]),
                      comps, tuple(Connection.parse(c) for c in d["connections"]),
                      d.get("parameterSets", {}))
        sys_.check()
        return sys_

    def check(self):
        for c in self.components.values():
            self.every(c.name)
        fed = set()
        for c in self.connections:
            for name in (c.source, c.target):
                if name not in self.components:
                    raise ValueError(f"{self.name}: connection '{c}' names the unknown component '{name}'")
            if (c.target, c.input) in fed:
                raise ValueError(f"{self.name}: {c.target}.{c.input} has more than one source")
            fed.add((c.target, c.input))

    def every(self, name: str) -> int:
        """A component's step in base steps."""
        ratio = self.components[name].step / self.base_step
        k = round(ratio)
        if k < 1 or abs(ratio - k) > 1e-9 * k:
            raise ValueError(f"{self.name}: {name}'s step {self.components[name].step} s is not a "
                             f"whole multiple of the base step {self.base_step} s")
        return k

    def variant(self, remove=(), add=(), values: dict | None = None, parameter_set: str = "nominal",
                components=(), steps: dict[str, float] | None = None,
                fmus: dict[str, str | Path] | None = None) -> "System":
        """A copy with components added (Component), connections removed or added
        ("a.x -> b.y"), parameter values changed in one set, components stepped at other
        rates ({name: step}) and FMU files of one's own in components' places ({name:
        path}): for a scenario's option that is not the described rig."""
        comps = dict(self.components)
        for c in components:
            if c.name in comps:
                raise ValueError(f"{self.name}: a component '{c.name}' is there already")
            comps[c.name] = c
        for name, fmu in (fmus or {}).items():
            if name not in comps:
                raise ValueError(f"{self.name}: no component '{name}' to put {fmu} in "
                                 f"(there are {', '.join(comps)})")
            comps[name] = replace(comps[name], fmu=fmu_file(fmu, name))
        for name, step in (steps or {}).items():
            if name not in comps:
                raise ValueError(f"{self.name}: no component '{name}' to step at {step} s")
            comps[name] = replace(comps[name], step=float(step))
        gone = {Connection.parse(c) for c in remove}
        missing = gone - set(self.connections)
        if missing:
            raise ValueError(f"{self.name}: no connection {', '.join(map(str, missing))} to remove")
        conns = tuple(c for c in self.connections if c not in gone) + tuple(Connection.parse(c) for c in add)
        sets = {k: dict(v) for k, v in self.parameter_sets.items()}
        if values:
            sets[parameter_set] = {**sets[parameter_set],
                                   "values": {**sets[parameter_set].get("values", {}), **values}}
        v = replace(self, components=comps, connections=conns, parameter_sets=sets)
        v.check()
        return v

    def parameters(self, set_name: str, start) -> dict[str, dict[str, float]]:
        """{component: {parameter: value}} of a parameter set. `start(component, name)` is
        an FMU's default, for the parameters a set scales."""
        if set_name not in self.parameter_sets:
            raise ValueError(f"{self.name}: no parameter set '{set_name}' "
                             f"(there are {', '.join(self.parameter_sets)})")
        s = self.parameter_sets[set_name]
        flat = dict(self.flat_parameters(s["base"], start)) if "base" in s else {}
        flat.update(s.get("values", {}))
        for key in s.get("scaled", []):
            comp, _, name = key.partition(".")
            flat[key] = s["scale"] * start(comp, name)
        out: dict[str, dict[str, float]] = {c: {} for c in self.components}
        for key, value in flat.items():
            comp, _, name = key.partition(".")
            if comp not in self.components:
                raise ValueError(f"{self.name}: parameter '{key}' names the unknown component '{comp}'")
            out[comp][name] = value
        return out

    def flat_parameters(self, set_name: str, start) -> dict[str, float]:
        return {f"{c}.{k}": v for c, p in self.parameters(set_name, start).items() for k, v in p.items()}

    def file(self) -> dict:
        """The description as systems/*.toml writes it (the compiled master's request)."""
        return {"name": self.name, "description": self.description, "baseStep": self.base_step,
                "stopTime": self.stop_time, "connections": [str(c) for c in self.connections],
                "components": [{"name": c.name, "model": c.model, "step": c.step}
                               for c in self.components.values()],
                "parameterSets": self.parameter_sets}


def fmu_file(path: str | Path, component: str) -> Path:
    p = Path(path).expanduser().resolve()
    if p.suffix != ".fmu" or not p.is_file():
        raise ValueError(f"the FMU for '{component}': {path} is not an .fmu file")
    return p


def parse_fmus(items: list[str]) -> dict[str, Path]:
    """`COMPONENT=PATH` items (a scenario's --fmu) as {component: path}."""
    out = {}
    for item in items:
        name, eq, path = item.partition("=")
        if not (eq and name and path):
            raise ValueError(f"--fmu {item!r}: expected COMPONENT=PATH, e.g. assistController=MyAssist.fmu")
        if name in out:
            raise ValueError(f"--fmu: '{name}' is given twice")
        out[name] = fmu_file(path, name)
    return out


def add_fmu_option(ap):
    """A scenario's --fmu COMPONENT=PATH (repeatable); fmus_of reads it."""
    ap.add_argument("--fmu", action="append", default=[], metavar="COMPONENT=PATH",
                    help="an FMU of your own in a component's place (e.g. assistController=MyAssist.fmu, "
                         "observer=MyObserver.fmu; docs/swap_a_block.md), repeatable; an assistController "
                         "adds the assist's place to the rig")


def add_master_option(ap, default: str = "fmpy"):
    """A scenario's --master fmpy|native."""
    ap.add_argument("--master", choices=MASTERS, default=default,
                    help=f"fmpy: the fmpy master; native: the compiled master (eps-run), the same numbers "
                         f"bit for bit at the FMUs' own speed (default {default})")


def fmus_of(ap, args) -> dict[str, Path]:
    """The parsed --fmu items, {component: path}; a bad item ends with the parser's usage error."""
    try:
        return parse_fmus(args.fmu)
    except ValueError as e:
        ap.error(str(e))


def open_slaves(system: System, version: int, log=None) -> dict:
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


def check_interfaces(system: System, slaves: dict):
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


def initialise(system: System, slaves: dict, parameter_set: str = "nominal", extra: dict | None = None,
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


def gauss_seidel(system: System, slaves: dict, stop: float, record: dict[str, list[str]],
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
        declared = {u.variable.name: inputs if u.dependencies is None else [d.name for d in u.dependencies]
                    for u in s.md.outputs}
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


def jacobi(system: System, slaves: dict, stop: float, record: dict[str, list[str]], sample: int = 1):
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


# ---- a run in either master ---------------------------------------------------------------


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


def simulate(system: System, version: int = 2, parameter_set: str = "nominal", extra: dict | None = None, *,
             stop: float | None = None, record: dict[str, list[str]], scheme: str = "gauss-seidel",
             sample: int = 1, limits=(), limits_from: float = 0.0, limits_every: int = 1,
             until: Until | None = None, param_from: dict[str, str] | None = None, log=None,
             master: str = "fmpy"):
    """Runs `system` in a master ("fmpy" or "native") and returns ({column: values}, wall
    time of the steps). The values are a parameter set's, `extra` ({component: {name:
    value}}) on top, and `param_from` (see `initialise`). `record` names the outputs to keep
    (by component; a column per name), every `sample` base steps (Jacobi: after each
    `sample` steps). `limits` are checked every `limits_every` base steps from
    `limits_from` (leaving one raises Diverged); `until` ends the run early. An FMU's
    Error raises fmpy's FMICallException (the native master's names the time and the
    component in a note); `log(status, message)` receives the FMUs' messages."""
    stop = system.stop_time if stop is None else stop
    if scheme not in ("gauss-seidel", "jacobi"):
        raise ValueError(f"scheme '{scheme}': expected gauss-seidel or jacobi")
    if master == "native":
        return _native(system, version, parameter_set, extra, stop, record, scheme, sample, tuple(limits),
                       limits_from, limits_every, until, param_from, log)
    if master != "fmpy":
        raise ValueError(f"master '{master}': allowed {', '.join(MASTERS)}")
    slaves = open_slaves(system, version, log)
    try:
        initialise(system, slaves, parameter_set, extra, param_from)
        if scheme == "jacobi":
            if limits or until:
                raise ValueError("the fmpy master checks limits and a stop condition in the Gauss-Seidel schedule")
            return jacobi(system, slaves, stop, record, sample)
        h = system.base_step
        first = round(limits_from / h)
        steps = itertools.count()

        def check(v):
            k = next(steps)
            if limits and k >= first and k % limits_every == 0:
                for lim in limits:
                    x = lim.value(v)
                    if not abs(x) <= lim.bound:  # also NaN
                        raise diverged(k * h, lim.name, lim.bound, x)
            return until is not None and v[until.signal] >= until.at_least

        r, wall = gauss_seidel(system, slaves, stop, record, until=check if (limits or until) else None,
                               watch=_watched(limits, until))
    finally:
        close(slaves)
    return ({c: v[::sample] for c, v in r.items()} if sample > 1 else r), wall


def _json_value(v):
    """A parameter's value as JSON carries it (numpy numbers as Python's, paths as text)."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    return str(v)


def _native(system, version, parameter_set, extra, stop, record, scheme, sample, limits, limits_from,
            limits_every, until, param_from, log):
    from eps.fmu import FMUS, STATUS_LABELS
    from eps import native

    req = {
        "system": system.file(), "fmi": version, "fmuDir": str(FMUS),
        "fmus": {c.name: str(c.fmu) for c in system.components.values() if c.fmu},
        "set": parameter_set,
        "params": [[f"{c}.{n}", _json_value(v)] for c, values in (extra or {}).items() for n, v in values.items()],
        "paramFrom": [[t, f] for t, f in (param_from or {}).items()],
        "stop": stop, "scheme": scheme, "record": [f"{c}.{x}" for c, xs in record.items() for x in xs],
        "sample": sample, "limits": [[lim.expression(), lim.bound] for lim in limits],
        "limitsFrom": limits_from, "limitsEvery": limits_every,
        "until": [".".join(until.signal), ">=", until.at_least] if until else None,
    }
    header, data = native.run(req)
    for _, status, text in header["messages"]:
        if log is None:
            print(f"[{STATUS_LABELS[min(status, 5)]}] {text}")
        else:
            log(status, text)
    end = header["end"]
    if end == "diverged":
        lim, value = limits[header["limit"]], header["value"]
        raise diverged(header["time"], lim.name, lim.bound, math.nan if value is None else value)
    if end == "failed":
        from fmpy.fmi1 import FMICallException

        e = FMICallException(function=header["function"], status=header["status"])
        when = "before the first step" if header["time"] is None else f"at t = {header['time']:.3f} s"
        detail = f" ({header['detail']})" if header.get("detail") else ""
        e.add_note(f"the compiled master: {header['component']} ({header['file']}): {header['function']}{detail} "
                   f"returned {header['statusName']} {when}")
        e.time, e.component = header["time"], header["component"]
        raise e
    return {c: data[:, i] for i, c in enumerate(_record_names(record))}, header["loopWall"]
