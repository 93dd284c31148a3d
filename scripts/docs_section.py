"""Replaces the generated part of a docs page: the text between <!-- NAME:begin --> and
<!-- NAME:end -->, written atomically. Shared by the scripts that write docs/reliability.md
(bad_input_table.py, fault_table.py, soak.py)."""
import os
import sys


def replace_section(path, name, text, tool):
    """Puts `text` between the NAME markers of `path`; exits naming `tool` if they are missing."""
    begin, end = "<!-- %s:begin -->" % name, "<!-- %s:end -->" % name
    with open(path) as f:
        doc = f.read()
    if begin not in doc or end not in doc:
        sys.exit("%s: %s has no %s ... %s markers" % (tool, path, begin, end))
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(head + begin + "\n" + text + end + tail)
    os.replace(tmp, path)
