"""What every command's parser shares: its description, the whole first paragraph of the
module's docstring (argparse otherwise gets one line of it, cut mid-sentence)."""


def description(doc: str) -> str:
    """The docstring's first paragraph, ending as a sentence."""
    first = (doc or "").strip().split("\n\n")[0].strip()
    return first[:-1] + "." if first.endswith(":") else first
