"""Generates the key table of scenes/README.md from scenes/schema.toml."""
from . import schema as sch
from .errors import show
from .scene import when_text
from .paths import REPO

README = REPO / "scenes" / "README.md"
BEGIN, END = "<!-- keys:begin (make docs) -->", "<!-- keys:end -->"


def _constraint(key):
    c, parts = key.checks, []
    if "choices" in c:
        parts.append(" \\| ".join(show(x) for x in c["choices"]))
    for name, op in (("min", "≥"), ("max", "≤"), ("greater_than", ">"), ("less_than", "<"),
                     ("max_key", "≤"), ("each_min", "each ≥"), ("each_max", "each ≤"),
                     ("each_greater_than", "each >"), ("each_max_key", "each ≤")):
        if name in c:
            parts.append(f"{op} {c[name] if name.endswith('_key') else show(c[name])}")
    if "length" in c:
        parts.append(f"length {c['length']}")
    if "min_length" in c:
        parts.append(f"length ≥ {c['min_length']}")
    if c.get("increasing"):
        parts.append("increasing")
    if key.when:
        parts.append(f"when {when_text(key.when)}")
    return "; ".join(parts)


def table():
    s = sch.load()
    lines = []
    for t in s.tables.values():
        head = "top level" if not t.path else f"[{t.path}]"
        req = "required" if t.required else ("optional, defaults apply when absent"
                                             if t.defaults_when_absent else "optional")
        lines += ["", f"### {head} — {req}", "", t.doc, ""]
        if t.one_of:
            lines += ["Exactly one of " + " or ".join("(" + ", ".join(g) + ")" for g in t.one_of)
                      + ".", ""]
        keys = [k for k in s.keys.values() if k.table == t.path]
        if not keys:
            continue
        lines += ["| key | type | unit | default | constraints | meaning |",
                  "|---|---|---|---|---|---|"]
        for k in keys:
            default = "**required**" if k.required else ("—" if k.default is None else
                                                          f"`{show(k.default) if not isinstance(k.default, list) else k.default}`")
            doc = k.doc.replace("|", "\\|")
            lines.append(f"| `{k.leaf}` | {k.type} | {k.unit or '—'} | {default} | "
                         f"{_constraint(k)} | {doc} |")
    return "\n".join(lines).strip() + "\n"


def render(text):
    head, _, rest = text.partition(BEGIN)
    _, _, tail = rest.partition(END)
    return f"{head}{BEGIN}\n{table()}{END}{tail}"


def main(check=False):
    text = README.read_text()
    new = render(text)
    if check:
        return new == text
    README.write_text(new)
    print(f"wrote {README}")
    return True
