"""What every command's parser shares: its description, the whole first paragraph of the
module's docstring (argparse otherwise gets one line of it, cut mid-sentence), its options
in named groups, the same titles in every command."""

# the groups' titles, in the order a command's help lists them where it has them
RUN = "the run"
RIG = "the rig"
LAW = "the assistance law"
BLOCKS = "your own blocks and parameters"
STUDY = "the study"
OUTPUT = "the output"
GROUPS = (RUN, RIG, LAW, BLOCKS, STUDY, OUTPUT)


def description(doc: str) -> str:
    """The docstring's first paragraph, ending as a sentence."""
    first = "\n".join(line.strip() for line in (doc or "").strip().split("\n\n")[0].splitlines())
    return first[:-1] + "." if first.endswith(":") else first


def _defaults_shown():
    import argparse

    class DefaultsShown(argparse.RawDescriptionHelpFormatter):
        """The description as written, and each option's default where its help does not
        say it already (and there is one to show)."""

        def _get_help_string(self, action):
            text = action.help or ""
            d = action.default
            if ("default" in text or d in (None, False, [], argparse.SUPPRESS)
                    or action.option_strings == [] or isinstance(action, argparse._HelpAction)):
                return text
            return f"{text} (default: %(default)s)" if text else "default: %(default)s"

    return DefaultsShown


def parser(doc: str, **kw):
    """A command's ArgumentParser: its description the docstring's first paragraph, each
    option's default shown (also an option's without a help text of its own), the groups of
    GROUPS in their order."""
    import argparse

    class Parser(argparse.ArgumentParser):
        def format_help(self):
            for a in self._actions:
                if a.help is None and a.option_strings and a.default not in (None, False, [], argparse.SUPPRESS):
                    a.help = "default: %(default)s"
            return super().format_help()

    ap = Parser(description=description(doc), formatter_class=_defaults_shown(), **kw)
    for title in GROUPS:  # made in this order; argparse leaves out the empty ones
        ap.add_argument_group(title)
    return ap


def group(ap, title: str):
    """The parser's option group of this title, made on first use, so that the shared
    options' helpers (the law's, --fmu and --param, --master) and the command's own options
    land in the same group."""
    for g in ap._action_groups:
        if g.title == title:
            return g
    return ap.add_argument_group(title)


def closest(name: str, choices, cutoff: float = 0.6) -> str | None:
    """The choice a misspelt name meant: the one equal to it but for case, else difflib's
    closest above `cutoff`; None when there is none."""
    import difflib

    choices = list(choices)
    same = [c for c in choices if c.lower() == name.lower()]
    near = same or difflib.get_close_matches(name, choices, n=1, cutoff=cutoff)
    return near[0] if near else None


def did_you_mean(name: str, choices, cutoff: float = 0.6) -> str:
    """The hint for an error message, ` (did you mean 'x'?)`, or nothing when no choice is
    close."""
    near = closest(name, choices, cutoff)
    return f" (did you mean '{near}'?)" if near else ""
