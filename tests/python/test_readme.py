"""The README and the manual in docs/: the README's fmpy snippet runs as written, it stays an
entry (at most 300 lines), every relative link of both resolves (file and heading), and the
block pages' variable tables match the FMUs."""

import re
from pathlib import Path

import pytest

from eps.fmu import ROOT, models

from eps.block_page import block_page, signal_table

MODELS = models()

README = (ROOT / "README.md").read_text()
DOCS = sorted((ROOT / "docs").rglob("*.md"))
# the block pages live in their models' folders
BLOCK_PAGES = sorted((ROOT / "src" / "models").glob("*/README.md"))
PAGES = [ROOT / "README.md", *DOCS, *BLOCK_PAGES]
LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(([^)\s]+)\)")


# the jargon a page must link to the glossary at its first use: (pattern, the glossary's
# heading anchor); acronyms and names by case, words in any case
TERMS = [
    (r"\bSSP\b", "ssp-osp"), (r"\bOSP\b", "ssp-osp"), (r"(?i)\bcannelloni\b", "cannelloni"),
    (r"(?i)\bGauss-Seidel\b", "gauss-seidel-jacobi"), (r"\bJacobi\b", "gauss-seidel-jacobi"),
    (r"(?i)\bfeedthrough\b", "feedthrough"), (r"(?i)\blockstep\b", "lockstep"),
    (r"(?i)\bvirtual torque sensor\b", "virtual-torque-sensor"), (r"\bCJME\b", "the-papers-driver-cjme-gains"),
    (r"\bsoftArm\b", "softarm"), (r"(?i)\balgebraic loops?\b", "algebraic-loop"),
]
GLOSSARY = ROOT / "docs" / "glossary.md"


def masked(text: str) -> str:
    """The text with what is not running prose blanked, positions kept: code blocks and
    spans, headings, link targets, HTML comments and a block page's variable table (the
    model description's words, eps-block-page's)."""
    blank = lambda m: re.sub(r"[^\n]", " ", m.group(0))  # noqa: E731
    for pattern in (r"^```.*?^```", r"`[^`\n]*`", r"^#{1,6} [^\n]*", r"\]\([^)\s]*\)", r"<!--.*?-->",
                    r"^\| name \| causality \|.*?(?=\n(?!\|)|\Z)"):
        text = re.sub(pattern, blank, text, flags=re.S | re.M)
    return text


def first_uses(page: Path):
    """(term's pattern, anchor, offset of its first use in the prose, the link target
    around it or None) for each term of TERMS the page uses."""
    text = page.read_text()
    prose_text = masked(text)
    spans = [(m.start(), m.end(), m.group(1)) for m in LINK.finditer(text)]
    for pattern, anchor in TERMS:
        m = re.search(pattern, prose_text)
        if m:
            around = [t for a, b, t in spans if a < m.start() and m.end() <= b]
            yield pattern, anchor, m.start(), (around[-1] if around else None)


def test_each_page_links_a_term_of_the_glossary_at_its_first_use():
    """A reader meets SSP, feedthrough, lockstep ... on any page first: there it is a link
    to its entry of docs/glossary.md (whose headings the patterns' anchors are)."""
    assert {a for _, a in TERMS} <= anchors(GLOSSARY)
    unlinked = []
    for page in PAGES:
        if page == GLOSSARY:
            continue
        text = page.read_text()
        for pattern, anchor, at, target in first_uses(page):
            path, _, frag = (target or "").partition("#")
            if not (target and (page.parent / path).resolve() == GLOSSARY and frag == anchor):
                line = text.count("\n", 0, at) + 1
                unlinked.append(f"{page.relative_to(ROOT)}:{line}: {pattern} (link it to glossary.md#{anchor})")
    assert not unlinked, "\n".join(unlinked)


COUNT = re.compile(r"\b\d+ (?:passed|skipped|failed|errors?\b|xfailed|(?:(?:unit|Rust|Python|integration) )?tests\b)")


def test_no_page_gives_a_count_of_tests():
    """The number of tests changes with every commit; a page that gave one (\"387 passed\")
    would be stale by the next, so the pages give the command and not its count."""
    found = [f"{p.relative_to(ROOT)}:{prose(p.read_text())[:m.start()].count(chr(10)) + 1}: {m.group(0)}"
             for p in PAGES for m in COUNT.finditer(prose(p.read_text()))]
    assert not found, found
    assert COUNT.search("pytest: 535 passed, 1 skipped") and COUNT.search("the 12 unit tests")
    assert not COUNT.search("the 0.2 Hz test of steering feel") and not COUNT.search("ISO 13674 test")


# what a clone's reader cannot open: the team's design notes beside the checkout, and the
# tracker's issues (another project's issue, named with its repository, is a citation)
UNSEEN = re.compile(r"DOMAIN\.md|DESIGN\.md|\.\./shared/(?!peers|perf|data|rig|paper)|the issue's|this issue|"
                    r"(?<!its )\bissues? #?\d+")


def test_no_page_leans_on_what_a_clone_does_not_have():
    """The pages stand on their own: no design note beside the checkout, no issue of the
    tracker (their facts are in docs/sources.md; the optional peers of ../shared are named
    as such)."""
    found = [f"{p.relative_to(ROOT)}: {m.group(0)}" for p in [*PAGES, ROOT / "fmus" / "README.md"]
             for m in UNSEEN.finditer(p.read_text())]
    assert not found, found
    assert UNSEEN.search("see ../shared/DOMAIN.md §6.4") and UNSEEN.search("as issue 36 asks")
    assert UNSEEN.search("the issue's targets")
    assert not UNSEEN.search("libcosim (its issue 246)") and not UNSEEN.search("../shared/peers/OMSimulator")


def test_the_timings_page_is_the_scripts_and_in_step_with_it():
    """docs/timings.md is what scripts/timings.py writes: its date and machine, and a row for
    each command the script measures (a command added to the script and not re-measured
    fails here)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("timings", ROOT / "scripts" / "timings.py")
    timings = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(timings)
    page = (ROOT / "docs" / "timings.md").read_text()
    assert re.search(r"^- measured: 20\d\d-\d\d-\d\d \d\d:\d\d UTC", page, flags=re.M), page
    assert re.search(r"^- machine: \d+ cores of .+, \d+ GiB, Linux ", page, flags=re.M), page
    rows = re.findall(r"^\| ([^|]+) \| `([^`]+)` \| ([\d.]+) – ([\d.]+) \| ([\d.]+) \|", page, flags=re.M)
    assert [(w, c) for w, c, *_ in rows] == [(w, " ".join(a.replace("{light}", "light.toml") for a in argv))
                                             for w, argv, _ in timings.COMMANDS]
    assert all(float(lo) <= float(med) <= float(hi) for *_, lo, hi, med in rows), rows


def test_the_term_checker_finds_an_unlinked_first_use(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("# SSP files\n\n`SSP` then the [SSP](../docs/glossary.md#ssp-osp) and a feedthrough.\n")
    uses = {a: t for _, a, _, t in first_uses(page)}
    assert uses == {"ssp-osp": "../docs/glossary.md#ssp-osp", "feedthrough": None}


def test_fmpy_snippet_runs(monkeypatch, capsys):
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    snippet = [b for b in blocks if "fmpy" in b]
    assert snippet, "no fmpy snippet in README.md"
    monkeypatch.chdir(ROOT)
    for code in snippet:
        exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "rackForce" in out


def test_the_readme_is_an_entry():
    lines = README.count("\n")
    assert lines <= 300, f"README.md has {lines} lines; the manual's place is docs/"


def prose(text: str) -> str:
    """The text without fenced code blocks and code spans, where a bracket is no link."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    return re.sub(r"`[^`\n]*`", "", text)


def anchors(page: Path) -> set[str]:
    """The headings' anchors as GitHub makes them: lower case, punctuation but hyphens and
    underscores dropped, spaces as hyphens."""
    out = set()
    for line in prose(page.read_text()).split("\n"):
        m = re.match(r"#{1,6} (.*)", line)
        if m:
            out.add(re.sub(r"[^\w\- ]", "", m.group(1).strip().lower()).replace(" ", "-"))
    return out


def links(page: Path) -> list[str]:
    return [t for t in LINK.findall(prose(page.read_text())) if not re.match(r"[a-z]+:", t)]


def test_the_link_reader_finds_links_and_anchors(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("# A title: with (punctuation)\n\nSee [the page](other.md#x), ![a plot](a.png) and "
                    "[out](https://example.org).\n\n```sh\n[not](a-link.md)\n```\n")
    assert links(page) == ["other.md#x", "a.png"]
    assert anchors(page) == {"a-title-with-punctuation"}


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves(page):
    broken = []
    for target in links(page):
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists():
            broken.append(f"{target}: no file {dest}")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            broken.append(f"{target}: {dest.name} has no heading '#{anchor}'")
    assert not broken, f"{page.relative_to(ROOT)}: " + "; ".join(broken)


def test_every_page_of_the_manual_is_linked():
    """Every page of docs/ is reached from the README or another page."""
    linked = {(page.parent / t.partition("#")[0]).resolve() for page in PAGES for t in links(page)}
    orphans = [p.relative_to(ROOT).as_posix() for p in DOCS if p.resolve() not in linked]
    assert not orphans, f"pages no link reaches: {orphans}"


@pytest.mark.parametrize("model", MODELS)
def test_signal_tables_match_the_model_descriptions(model):
    text = block_page(model).read_text()
    for row in signal_table(model):
        assert row in text, f"{block_page(model).relative_to(ROOT)} lacks or has a stale row: {row}\n" \
                            f"(regenerate with: .venv/bin/eps-block-page {model})"


def test_fmus_readme_lists_every_packaged_fmu():
    """fmus/README.md (tracked) says what every file a build writes there is: the FMUs by
    their pattern, one per model and FMI version, and each rig's system files by name."""
    text = (ROOT / "fmus" / "README.md").read_text()
    fmus = sorted(p.relative_to(ROOT / "fmus").as_posix() for p in (ROOT / "fmus").glob("fmi*/*.fmu"))
    assert fmus == sorted(f"fmi{v}/{m}.fmu" for m in MODELS for v in (2, 3)), "the FMUs are not one per model and version"
    assert "`fmi2/<Name>.fmu`, `fmi3/<Name>.fmu`" in text
    systems = sorted(p.relative_to(ROOT / "fmus").as_posix()
                     for pattern in ("*.ssp", "osp/*.ssp", "osp/*/*.xml") for p in (ROOT / "fmus").glob(pattern))
    assert systems, "no system files: run the packaging first"
    for name in systems:
        assert f"`{name}`" in text, f"fmus/README.md does not list {name}"
