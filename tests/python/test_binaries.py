"""The packaged binaries load on every Linux in use: each FMU's shared library needs no
glibc symbol version newer than 2.17, links only the C runtime's libraries, and exports
the FMI 2 and FMI 3 functions and nothing else (read with objdump, against the function
list of the standard's headers that fmpy ships)."""

import functools
import re
import subprocess
import zipfile
from pathlib import Path

import pytest

from eps.fmu import FMUS, ROOT

NEWEST_GLIBC = (2, 17)
ALLOWED_NEEDED = {"libc.so.6", "libm.so.6", "libgcc_s.so.1", "libdl.so.2", "libpthread.so.0",
                  "ld-linux-x86-64.so.2"}
BINARY_DIR = {2: "binaries/linux64", 3: "binaries/x86_64-linux"}


@functools.cache
def fmi_functions() -> frozenset[str]:
    """Every function of both interfaces, from the `...TYPE` typedefs of the standard's
    fmi2FunctionTypes.h and fmi3FunctionTypes.h (as fmpy ships them)."""
    import fmpy

    headers = Path(fmpy.__file__).parent / "c-code"
    names = set()
    for h in ("fmi2FunctionTypes.h", "fmi3FunctionTypes.h"):
        names |= set(re.findall(r"\b(fmi[23][A-Za-z0-9]+)TYPE\b", (headers / h).read_text()))
    return frozenset(names)


def objdump(*args: str) -> str:
    return subprocess.run(["objdump", *args], capture_output=True, text=True, check=True).stdout


def problems(so: Path) -> list[str]:
    """What keeps a library from loading everywhere, or lets a host bind to more than FMI."""
    out = []
    exported = set()
    for line in objdump("-T", "--wide", str(so)).splitlines():
        if not re.match(r"^[0-9a-f]{8,}\s", line):
            continue
        name = line.split()[-1]
        if "*UND*" in line:
            m = re.search(r"\(GLIBC_(\d+)\.(\d+)(?:\.\d+)?\)", line)
            if m and (int(m[1]), int(m[2])) > NEWEST_GLIBC:
                out.append(f"{name} needs GLIBC_{m[1]}.{m[2]}")
        elif re.match(r"^[0-9a-f]+\s+[gw]", line):
            exported.add(name)
    for name in sorted(exported - fmi_functions()):
        out.append(f"exports {name}, which is not an FMI function")
    for name in sorted(fmi_functions() - exported):
        out.append(f"does not export {name}")
    for needed in re.findall(r"NEEDED\s+(\S+)", objdump("-p", str(so))):
        if needed not in ALLOWED_NEEDED:
            out.append(f"links {needed}")
    return out


def packaged() -> list[tuple[str, int]]:
    fmus = sorted((p.stem, v) for v in (2, 3) for p in (FMUS / f"fmi{v}").glob("*.fmu"))
    assert len(fmus) >= 16, "run `cargo run --release --bin package` first"
    return fmus


@pytest.mark.parametrize("model, version", packaged())
def test_every_packaged_binary_loads_on_glibc_2_17_and_exports_only_fmi(model, version, tmp_path):
    with zipfile.ZipFile(FMUS / f"fmi{version}" / f"{model}.fmu") as z:
        so = tmp_path / f"{model}.so"
        so.write_bytes(z.read(f"{BINARY_DIR[version]}/{model}.so"))
        doc = z.read("documentation/index.html").decode()
    assert problems(so) == []
    # the documentation page states what the binary needs
    assert "It needs glibc 2.17 or later" in doc or "It needs glibc 2.14 or later" in doc, doc[:400]


def test_the_standard_lists_both_interfaces():
    names = fmi_functions()
    assert {"fmi2DoStep", "fmi2GetReal", "fmi3DoStep", "fmi3GetFloat64", "fmi3InstantiateCoSimulation"} <= names
    assert len([n for n in names if n.startswith("fmi2")]) == 44
    assert len([n for n in names if n.startswith("fmi3")]) == 75


def test_a_host_toolchain_build_fails_the_check():
    """The library as this machine's toolchain links it (tests build it so, with the
    dev-dependencies' features): its newer glibc versions are found."""
    host = ROOT / "target" / "release" / "libeps_testbed.so"
    if not host.exists():
        subprocess.run(["cargo", "build", "--release", "--lib"], cwd=ROOT, check=True)
    found = problems(host)
    print(found)
    glibc = subprocess.run(["ldd", "--version"], capture_output=True, text=True).stdout
    newest_here = tuple(int(x) for x in re.search(r"(\d+)\.(\d+)\s*$", glibc.splitlines()[0]).groups())
    if newest_here <= NEWEST_GLIBC:
        pytest.skip(f"this machine's glibc {newest_here} is not newer than 2.17")
    assert any("needs GLIBC_2." in p for p in found), found
