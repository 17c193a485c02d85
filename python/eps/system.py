"""One description of a rig, `systems/<name>.toml` (its FMUs, their rates, the connections
and the parameter sets), and the two fmpy masters that run it (their loops in
eps.schedules, named here too):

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
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from eps.cli import BLOCKS, RUN, closest, did_you_mean, group
from eps.fmu import ROOT
# the fmpy schedules and the limits, under this module's names too (eps.system.Diverged, …)
from eps.schedules import (Diverged, Limit, Until, _record_names, _watched, check_interfaces, close, diverged,
                           gauss_seidel, initialise, jacobi, open_slaves)

__all__ = ["MASTERS", "SYSTEMS", "Component", "Connection", "Diverged", "Limit", "System", "Until",
           "add_fmu_option", "add_master_option", "add_param_option", "block", "check_places", "check_interfaces", "close", "diverged", "fmu_file", "fmus_of",
           "gauss_seidel", "initialise", "jacobi", "open_slaves", "params_of", "parse_fmus", "parse_params", "simulate"]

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
    # the components a variant stepped at a rate of its own (`variant(steps=)`), which a
    # set's `steps` leave alone
    stepped: frozenset[str] = frozenset()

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
        for name in self.parameter_sets:
            for comp, step in self.set_steps(name).items():
                if comp not in self.components:
                    raise ValueError(f"{self.name}: parameter set '{name}' steps the unknown component '{comp}'"
                                     f"{did_you_mean(comp, self.components)}")
                if self._base_steps(step) is None:
                    raise ValueError(f"{self.name}: parameter set '{name}' steps {comp} at {step} s, not a "
                                     f"whole multiple of the base step {self.base_step} s")
        fed = set()
        for c in self.connections:
            for name in (c.source, c.target):
                if name not in self.components:
                    raise ValueError(f"{self.name}: connection '{c}' names the unknown component '{name}'")
            if (c.target, c.input) in fed:
                raise ValueError(f"{self.name}: {c.target}.{c.input} has more than one source")
            fed.add((c.target, c.input))

    def _base_steps(self, step: float) -> int | None:
        """`step` in base steps, None where it is not a whole multiple of the base step."""
        ratio = step / self.base_step
        k = round(ratio)
        return k if k >= 1 and abs(ratio - k) <= 1e-9 * k else None

    def every(self, name: str) -> int:
        """A component's step in base steps."""
        k = self._base_steps(self.components[name].step)
        if k is None:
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
                raise ValueError(f"{self.name}: no component '{name}' to put {fmu} in{did_you_mean(name, comps)}; "
                                 f"there are {', '.join(comps)}")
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
        v = replace(self, components=comps, connections=conns, parameter_sets=sets,
                    stepped=self.stepped | set(steps or {}))
        v.check()
        return v

    def set_steps(self, set_name: str) -> dict[str, float]:
        """{component: step} of a set that steps components at rates of its own (`steps`),
        its base's first (the virtual torque sensor's Observer at 1 ms)."""
        chain, at = [], set_name
        while at is not None and at in self.parameter_sets and len(chain) <= len(self.parameter_sets):
            chain.append(self.parameter_sets[at])
            at = self.parameter_sets[at].get("base")
        out: dict[str, float] = {}
        for s in reversed(chain):
            out.update({c: float(v) for c, v in s.get("steps", {}).items()})
        return out

    def stepped_as(self, set_name: str) -> "System":
        """The system as a master runs it with the set `set_name`: the components stepped as
        the set says, but for those a variant stepped itself."""
        steps = {c: v for c, v in self.set_steps(set_name).items() if c not in self.stepped}
        comps = {n: (replace(c, step=steps[n]) if n in steps else c) for n, c in self.components.items()}
        return replace(self, components=comps)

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
        """The description as systems/*.toml writes it (the compiled master's request), the
        sets without their `steps`: the components' steps are those to run with (`stepped_as`)."""
        return {"name": self.name, "description": self.description, "baseStep": self.base_step,
                "stopTime": self.stop_time, "connections": [str(c) for c in self.connections],
                "components": [{"name": c.name, "model": c.model, "step": c.step}
                               for c in self.components.values()],
                "parameterSets": {n: {k: v for k, v in s.items() if k != "steps"}
                                  for n, s in self.parameter_sets.items()}}


def fmu_file(path: str | Path, component: str) -> Path:
    """The file of an FMU of one's own, refused where it does not exist or is not a zip."""
    import zipfile

    p = Path(path).expanduser().resolve()
    if not p.exists():
        raise ValueError(f"the FMU for '{component}': {path} does not exist")
    if not p.is_file():
        raise ValueError(f"the FMU for '{component}': {path} is not a file")
    if not zipfile.is_zipfile(p):
        raise ValueError(f"the FMU for '{component}': {path} is not a zip file (an FMU is one)"
                         + (", it is empty" if p.stat().st_size == 0 else ""))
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
    group(ap, BLOCKS).add_argument("--fmu", action="append", default=[], metavar="COMPONENT=PATH",
                    help="an FMU of your own in a component's place (e.g. assistController=MyAssist.fmu, "
                         "observer=MyObserver.fmu; docs/swap_a_block.md), repeatable; an assistController "
                         "adds the assist's place to the rig")


def check_places(ap, fmus: dict, places: list[str], rig: str) -> None:
    """Refuses an --fmu place the rig does not have, with the closest one and every place."""
    for k in fmus:
        if k not in places:
            ap.error(f"--fmu {k}=...: no place '{k}' in {rig}{did_you_mean(k, places)}; "
                     f"the places are {', '.join(places)}")


def add_param_option(ap):
    """A scenario's --param COMPONENT.NAME=VALUE (repeatable); params_of reads it."""
    group(ap, BLOCKS).add_argument("--param", action="append", default=[], metavar="COMPONENT.NAME=VALUE",
                    help="set a parameter of a component's FMU, the project's or your own (repeatable), "
                         "checked against that FMU's model description")


def _typed(v, text: str, where: str):
    """`text` as the value of the variable `v` (fmpy's), or ValueError naming what is allowed."""
    import math

    ty = v.type
    if ty == "String":
        return text
    if ty == "Boolean":
        if text.lower() in ("true", "1"):
            return True
        if text.lower() in ("false", "0"):
            return False
        raise ValueError(f"{where} = {text!r}: {v.name} is a Boolean: allowed true or false")
    items = {i.name: int(i.value) for i in getattr(v.declaredType, "items", None) or []}
    try:
        value = int(text) if ty not in ("Real", "Float64", "Float32") else float(text)
    except ValueError:
        if text in items:
            value = items[text]
        else:
            kind = "an integer" if ty not in ("Real", "Float64", "Float32") else "a number"
            hint = did_you_mean(text, items) or (f" or one of {', '.join(items)}" if items else "")
            raise ValueError(f"{where} = {text!r}: {v.name} takes {kind}{hint}") from None
    lo = float(v.min) if v.min is not None else -math.inf
    hi = float(v.max) if v.max is not None else math.inf
    if not (math.isfinite(value) and lo <= value <= hi):
        unit = f" {v.unit}" if getattr(v, "unit", None) else ""
        raise ValueError(f"{where} = {text}: out of range for {v.name}: allowed [{lo:g}, {hi:g}]{unit}")
    return value


def parse_params(items: list[str], system: "System", version: int,
                 optional: dict[str, str] | None = None) -> dict[str, dict]:
    """`COMPONENT.NAME=VALUE` items (a scenario's --param) as {component: {name: value}},
    each value typed and checked against the description of that component's FMU (its own
    file where the rig names one): an unknown component or parameter (with the closest
    name), a value of the wrong type or out of the declared range is refused with what is
    allowed."""
    from eps.fmu import fmu_path, unzipped

    out: dict[str, dict] = {}
    declared: dict[str, dict] = {}
    for item in items:
        key, eq, text = item.partition("=")
        comp, dot, name = key.strip().partition(".")
        if not (eq and dot and comp and name):
            raise ValueError(f"--param {item!r}: expected COMPONENT.NAME=VALUE, e.g. assistController.boostScale=0.5")
        if comp not in system.components:
            places = [*system.components, *(optional or {})]
            meant = closest(comp, places, cutoff=0.5)
            if meant in (optional or {}) and meant not in system.components:
                raise ValueError(f"--param {item}: no component '{comp}' in this run: {optional[meant]}")
            hint = f" (did you mean '{meant}'?)" if meant else ""
            raise ValueError(f"--param {item}: no component '{comp}' in {system.name}{hint}; "
                             f"allowed {', '.join(system.components)}")
        c = system.components[comp]
        if comp not in declared:
            path = Path(c.fmu) if c.fmu else fmu_path(c.model, version)
            declared[comp] = {v.name: v for v in unzipped(path)[0].modelVariables}
        v = declared[comp].get(name)
        if v is None or v.causality != "parameter":
            params = sorted(n for n, x in declared[comp].items() if x.causality == "parameter")
            if v is None:
                raise ValueError(f"--param {item}: {comp} ({c.fmu or c.model}) has no parameter "
                                 f"'{name}'{did_you_mean(name, params)}")
            raise ValueError(f"--param {item}: {comp}: '{name}' is an {v.causality}, not a parameter; "
                             f"its parameters are {', '.join(params)}")
        out.setdefault(comp, {})[name] = _typed(v, text.strip(), f"--param {comp}.{name}")
    return out


def block(component: str, model: str) -> "System":
    """A rig of one FMU (a block alone), for --param."""
    return System(name=f"the {model} alone", description="", base_step=1e-3, stop_time=1.0,
                  components={component: Component(component, model, 1e-3)}, connections=(), parameter_sets={})


def params_of(ap, args, system: "System", version: int, optional: dict[str, str] | None = None) -> dict[str, dict]:
    """--param's values for `system`, or the command's usage line and the reason."""
    try:
        return parse_params(args.param, system, version, optional)
    except ValueError as e:
        ap.error(str(e))


def add_master_option(ap, default: str = "fmpy"):
    """A scenario's --master fmpy|native."""
    group(ap, RUN).add_argument("--master", choices=MASTERS, default=default,
                    help=f"fmpy: the fmpy master; native: the compiled master (eps-run), the same numbers "
                         f"bit for bit at the FMUs' own speed (default {default})")


def fmus_of(ap, args) -> dict[str, Path]:
    """The parsed --fmu items, {component: path}; a bad item ends with the parser's usage error."""
    try:
        return parse_fmus(args.fmu)
    except ValueError as e:
        ap.error(str(e))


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
    system = system.stepped_as(parameter_set)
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
