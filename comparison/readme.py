"""README.md's generated parts: a command that measures something writes its table between
`<!-- NAME:begin -->` and `<!-- NAME:end -->`, so that no measured number is copied by hand."""
from .paths import REPO

README = REPO / "README.md"


def put(name, text, readme=README):
    """Replaces what README holds between NAME's markers; False when they are missing."""
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    s = readme.read_text()
    if begin not in s or end not in s:
        return False
    a, b = s.index(begin) + len(begin), s.index(end)
    readme.write_text(s[:a] + "\n" + text + "\n" + s[b:])
    return True
