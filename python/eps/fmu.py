"""The FMU layer: the project's FMU files, each unzipped once per content into a shared
folder, the start values of their descriptions, and a small driver around fmpy's
FMU2Slave/FMU3Slave (`Slave`, `Reals`) with the FMUs' messages passed to a handler."""

from __future__ import annotations

import hashlib
import itertools
import os
import shutil
import tempfile
import time
from pathlib import Path


ROOT = Path(__file__).resolve().parents[2]
FMUS = ROOT / "fmus"


def model_folders() -> dict[str, Path]:
    """The models exported as FMUs, by name, and their folders: the packaging writes the
    descriptions of each entry of the library's `models!` list (src/models/mod.rs) into its
    folder, and tests/model_description.rs checks that those and no others are there. (A
    Monte Carlo worker's copy of the package has no src/, and needs no list.)"""
    import xml.etree.ElementTree as ET

    found = {ET.parse(p).getroot().get("modelName"): p.parent
             for p in (ROOT / "src" / "models").glob("*/modelDescription-fmi2.xml")}
    if not found:
        raise FileNotFoundError(f"no src/models/*/modelDescription-fmi2.xml under {ROOT}")
    return dict(sorted(found.items()))


def models() -> list[str]:
    """The names of the models exported as FMUs (model_folders)."""
    return list(model_folders())


def fmu_path(name: str, version: int) -> Path:
    p = FMUS / f"fmi{version}" / f"{name}.fmu"
    if not p.exists():
        raise FileNotFoundError(f"{p} is missing: run `cargo run --release --bin package` first")
    return p


# An FMU file is unzipped once into a folder named by its content (SHA-256), shared by every
# process: a Monte Carlo worker opens thousands of instances (an unzip per instance filled
# /tmp), and a copy per process was left behind by each process that ends without its exit
# handlers (Dask and pool workers: about 170 MB per test run). A copy unused for a week is
# removed. EPS_UNZIP_DIR chooses the folder.
UNZIP_DIR = Path(os.environ.get("EPS_UNZIP_DIR") or Path(tempfile.gettempdir()) / f"eps_testbed-{os.getuid()}-fmus")
UNUSED_FOR = 7 * 24 * 3600.0
_UNZIPPED: dict[tuple, tuple] = {}


def _unzip_dir() -> Path:
    UNZIP_DIR.mkdir(mode=0o700, parents=True, exist_ok=True)
    if UNZIP_DIR.stat().st_uid != os.getuid():
        raise PermissionError(f"{UNZIP_DIR} belongs to another user: set EPS_UNZIP_DIR to a folder of yours")
    return UNZIP_DIR


def _prune(root: Path, now: float):
    """Removes the copies not used for UNUSED_FOR seconds, and unzips left half done."""
    for d in root.iterdir():
        try:
            age = now - d.stat().st_mtime
        except FileNotFoundError:
            continue
        if age > (UNUSED_FOR if not d.name.startswith(".") else 3600.0):
            shutil.rmtree(d, ignore_errors=True)


def unzipped(path: Path):
    """(model description, unzip directory) of an FMU file; the file is unzipped once for
    its content (and looked at once per process: a rebuilt file, of another size or time,
    is looked at again)."""
    from fmpy import extract, read_model_description

    st = path.stat()
    key = (str(path.resolve()), st.st_size, st.st_mtime_ns)
    if key not in _UNZIPPED:
        root = _unzip_dir()
        d = root / f"{path.stem}-{hashlib.sha256(path.read_bytes()).hexdigest()[:32]}"
        if d.is_dir():
            os.utime(d)  # its last use, for _prune
        else:
            _prune(root, time.time())
            # unzipped aside, then renamed: another process never sees a part of it
            part = tempfile.mkdtemp(prefix=f".{d.name}.", dir=root)
            try:
                extract(str(path), unzipdir=part)
                try:
                    os.rename(part, d)
                except OSError:
                    if not d.is_dir():  # not another process's copy, made meanwhile
                        raise
            finally:
                shutil.rmtree(part, ignore_errors=True)
        _UNZIPPED[key] = (read_model_description(str(d)), str(d))
    return _UNZIPPED[key]


# fmpy formats an FMI 2 logger's variadic arguments in a native proxy that forwards to ONE
# process-wide Python function, the one of the last addLoggerProxy call. So every Slave's
# callbacks install this same dispatcher, kept alive here; it finds the Slave's handler by
# the componentEnvironment the FMU hands back, and prints as fmpy does for any other
# instance (fmpy's default callbacks end here too once the proxy points to it).
_FMI2_HANDLERS: dict[int, object] = {}
_FMI2_KEYS = itertools.count(1)


# how a message of each FMI status is printed where no handler takes it, as fmpy prints it
STATUS_LABELS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]


def _fmi2_dispatch(env, name, status, category, text):
    handler = _FMI2_HANDLERS.get(env or 0)
    if handler is None:
        print(f"[{STATUS_LABELS[status]}] {text.decode('utf-8')}")
    else:
        handler(int(status), text.decode("utf-8"))


_FMI2_DISPATCHER = None


def _fmi2_callbacks(log):
    """FMI 2 callbacks whose messages reach log(status, message); returns (callbacks, key
    to release when the instance is freed)."""
    global _FMI2_DISPATCHER
    from ctypes import byref

    from fmpy import calloc, free
    from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                           fmi2CallbackLoggerTYPE)
    from fmpy.logging import addLoggerProxy

    if _FMI2_DISPATCHER is None:
        _FMI2_DISPATCHER = fmi2CallbackLoggerTYPE(_fmi2_dispatch)
    key = next(_FMI2_KEYS)
    _FMI2_HANDLERS[key] = log
    cb = fmi2CallbackFunctions()
    cb.logger = _FMI2_DISPATCHER
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    cb.componentEnvironment = key
    addLoggerProxy(byref(cb))
    return cb, key


def start_values(model: str, version: int = 2) -> dict:
    """The declared start values of a model's variables, from its FMU's description:
    numbers as floats (booleans as 0/1), strings as they are."""
    md, _ = unzipped(fmu_path(model, version))
    out = {}
    for v in md.modelVariables:
        if v.start is None:
            continue
        if v.type == "String":
            out[v.name] = v.start
        elif v.type == "Boolean":
            out[v.name] = float(str(v.start).lower() in ("true", "1"))
        else:
            out[v.name] = float(v.start)
    return out


# the type names of FMI 2 and FMI 3 reals in fmpy's model description
REAL_TYPES = ("Real", "Float64")


class Reals:
    """Real variables of one FMU instance, by value reference, with their C arrays made
    once: a master's get and set at every step calls the FMU's function straight (the
    symbol fmpy loaded, through a prototype without argument types), without fmpy's
    per-call arrays, conversions and wrappers. A status above Warning raises fmpy's
    FMICallException, as fmpy does."""

    __slots__ = ("_values", "_get", "_set", "_args", "_names")

    def __init__(self, slave: "Slave", vrs: list[int]):
        from ctypes import c_double, c_size_t, c_uint32, c_void_p

        n = len(vrs)
        self._values = (c_double * n)()
        refs = (c_uint32 * n)(*vrs)
        # the arguments as C values once, for a prototype without argument types: ctypes'
        # conversions were half the cost of a call (2.6 against 1.3 us per get here)
        instance, count = c_void_p(slave.fmu.component), c_size_t(n)
        if slave.version == 2:
            self._names = ("fmi2GetReal", "fmi2SetReal")
            self._args = (instance, refs, count, self._values)
        else:
            self._names = ("fmi3GetFloat64", "fmi3SetFloat64")
            self._args = (instance, refs, count, self._values, count)
        self._get, self._set = (_untyped(slave.fmu, f) for f in self._names)

    def get(self) -> list[float]:
        status = self._get(*self._args)
        if status > 1:
            _failed(self._names[0], status)
        return self._values[:]

    def set(self, values) -> None:
        self._values[:] = values
        status = self._set(*self._args)
        if status > 1:
            _failed(self._names[1], status)


def _untyped(fmu, name: str):
    """The FMU's C function `name` (fmpy's loaded symbol) as a prototype that returns the
    status and takes its arguments as given: C values only, none converted."""
    from ctypes import CFUNCTYPE, c_int, c_void_p, cast

    return CFUNCTYPE(c_int)(cast(fmu._functions[name], c_void_p).value)


def _failed(function: str, status: int):
    from fmpy.fmi1 import FMICallException

    raise FMICallException(function=function, status=status)


class Slave:
    """Drives one FMU instance by variable name, FMI 2 or 3, through fmpy."""

    def __init__(self, name: str | Path, version: int, instance_name: str = "instance", log=None,
                 logging_on: bool = False):
        """`name`: a model of fmus/ (EpsPlant, ...) or the path of an .fmu file. `log`: None
        prints the FMU's messages (fmpy's default); a callable receives each as
        log(status, message), status 0 OK ... 4 Fatal."""
        self.version = version
        self.path = Path(name) if str(name).endswith(".fmu") else fmu_path(name, version)
        self.md, self.unzipdir = unzipped(self.path)
        if not self.md.fmiVersion.startswith(f"{version}."):
            raise ValueError(f"{self.path}: an FMI {self.md.fmiVersion} FMU, where the run is FMI {version}")
        if self.md.coSimulation is None:
            raise ValueError(f"{self.path}: not a co-simulation FMU")
        self.vars = {v.name: v for v in self.md.modelVariables}
        common = dict(guid=self.md.guid, unzipDirectory=self.unzipdir,
                      modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=instance_name)
        if version == 2:
            from fmpy.fmi2 import FMU2Slave

            self.fmu = FMU2Slave(**common)
            self._callbacks, self._log_key = _fmi2_callbacks(log) if log is not None else (None, None)
            self.fmu.instantiate(loggingOn=logging_on, callbacks=self._callbacks)
        else:
            from fmpy.fmi3 import FMU3Slave

            self.fmu = FMU3Slave(**common)
            self._log_key = None
            message = None if log is None else (lambda env, status, category, text: log(int(status), text.decode()))
            self.fmu.instantiate(loggingOn=logging_on, logMessage=message)
        self.time = 0.0
        self.initialized = False
        self._gets: dict[tuple, Reals] = {}
        self._sets: dict[tuple, Reals | bool] = {}
        self._do_step = self._stepper()

    def _stepper(self):
        """doStep(t, h), calling the FMU's function straight (arguments as C values)."""
        from ctypes import byref, c_bool, c_double, c_int, c_void_p

        instance = c_void_p(self.fmu.component)
        if self.version == 2:
            raw = _untyped(self.fmu, "fmi2DoStep")
            discard = c_int(1)  # noSetFMUStatePriorToCurrentPoint

            def step(t, h):
                status = raw(instance, c_double(t), c_double(h), discard)
                if status > 1:
                    _failed("fmi2DoStep", status)
        else:
            raw = _untyped(self.fmu, "fmi3DoStep")
            flags = [c_bool() for _ in range(3)]
            last = c_double()
            out = (c_bool(True),) + tuple(byref(f) for f in flags) + (byref(last),)

            def step(t, h):
                status = raw(instance, c_double(t), c_double(h), *out)
                if status > 1:
                    _failed("fmi3DoStep", status)
        return step

    def reals(self, names) -> Reals:
        """The real variables `names` as one Reals (get and set by value reference)."""
        for n in names:
            v = self.vars.get(n)
            if v is None:
                raise ValueError(f"{self.path}: no variable '{n}'")
            if v.type not in REAL_TYPES:
                raise TypeError(f"{self.path.name}: {n} is {v.type}, not a real")
        return Reals(self, [self.vr(n) for n in names])

    def vr(self, name: str) -> int:
        return self.vars[name].valueReference

    def enter_init(self, start_time: float = 0.0):
        """setupExperiment + enterInitializationMode (FMI 2) or its FMI 3 form."""
        if self.version == 2:
            self.fmu.setupExperiment(startTime=start_time)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=start_time)

    def init(self, start_time: float = 0.0, **params):
        self.enter_init(start_time)
        self.set(**params)
        self.fmu.exitInitializationMode()
        self.time = start_time
        self.initialized = True

    def set(self, **values):
        if not values:
            return
        key = tuple(values)
        fast = self._sets.get(key)
        if fast is None:
            # names that are all reals are set in one call, through arrays made once
            real = all(n in self.vars and self.vars[n].type in REAL_TYPES for n in key)
            fast = self._sets[key] = self.reals(key) if real else False
        if fast:
            fast.set([float(v) for v in values.values()])
            return
        for name, value in values.items():
            v = self.vars.get(name)
            if v is None:
                raise ValueError(f"{self.path}: no variable '{name}' to set to {value!r}")
            if v.type in REAL_TYPES:
                (self.fmu.setReal if self.version == 2 else self.fmu.setFloat64)([v.valueReference], [float(value)])
            elif v.type == "Enumeration":
                (self.fmu.setInteger if self.version == 2 else self.fmu.setInt64)([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            elif v.type in ("Integer", "Int32"):
                (self.fmu.setInteger if self.version == 2 else self.fmu.setInt32)([v.valueReference], [int(value)])
            elif v.type == "String":
                self.fmu.setString([v.valueReference], [str(value)])
            else:
                raise TypeError(f"{name}: {v.type}")

    def get_int(self, name: str) -> int:
        v = self.vars[name]
        if v.type == "Boolean":
            return int(self.fmu.getBoolean([v.valueReference])[0])
        return int((self.fmu.getInteger if self.version == 2 else self.fmu.getInt32)([v.valueReference])[0])

    def get(self, *names) -> list[float]:
        r = self._gets.get(names)
        if r is None:
            r = self._gets[names] = self.reals(names)
        return r.get()

    def step(self, h: float):
        self._do_step(self.time, h)
        self.time += h

    def step_at(self, t: float, h: float):
        """doStep from the communication point t (a master's own clock); the instance's time
        becomes t + h."""
        self._do_step(t, h)
        self.time = t + h

    def close(self):
        if self.initialized:
            try:
                self.fmu.terminate()
            except Exception:  # noqa: BLE001 - an instance in Error cannot terminate
                pass
        self.fmu.freeInstance()
        _FMI2_HANDLERS.pop(self._log_key, None)
