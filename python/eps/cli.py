"""What every command's parser shares: its description, the whole first paragraph of the
module's docstring (argparse otherwise gets one line of it, cut mid-sentence)."""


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
    option's default shown (also an option's without a help text of its own)."""
    import argparse

    class Parser(argparse.ArgumentParser):
        def format_help(self):
            for a in self._actions:
                if a.help is None and a.option_strings and a.default not in (None, False, [], argparse.SUPPRESS):
                    a.help = "default: %(default)s"
            return super().format_help()

    return Parser(description=description(doc), formatter_class=_defaults_shown(), **kw)
