"""The mutation score per module from ``mutmut results --all true`` on stdin (``make mutation``).

A survivor named in the equivalents file (one ``mutant_name: reason`` a line, ``#`` comments) is judged
equivalent: it counts neither way. Every other survivor is listed; the exit status is 1 if there is any.
"""

from __future__ import annotations

import re
import sys
from collections import Counter
from pathlib import Path

DETECTED = {"killed", "timeout", "caught by type check", "segfault"}
LINE = re.compile(r"^\s*(?P<name>\S+): (?P<status>.+)$")


def module_of(mutant: str) -> str:
    """``hardware_actor.safety.xǁCylinderǁviolated__mutmut_3`` -> ``hardware_actor.safety``."""
    return re.split(r"\.x[_ǁ]", mutant, maxsplit=1)[0]


def equivalents(path: Path) -> dict[str, str]:
    """Mutant name -> why it is equivalent, from ``path``."""
    out = {}
    for raw in path.read_text().splitlines():
        line = raw.split("#", 1)[0].strip()
        if line:
            name, _, reason = line.partition(":")
            if not reason.strip():
                raise ValueError(f"{path}: {raw!r} gives no reason")
            out[name.strip()] = reason.strip()
    return out


def main() -> int:
    """Print each module's score and its unexplained survivors."""
    known = equivalents(Path(sys.argv[1]))
    counts: dict[str, Counter[str]] = {}
    unexplained = []
    for line in sys.stdin:
        m = LINE.match(line)
        if not m:
            continue
        name, status = m["name"], m["status"].strip()
        if status == "survived" and name in known:
            status = "equivalent"
        elif status == "survived":
            unexplained.append(name)
        counts.setdefault(module_of(name), Counter())[status] += 1
    for module, c in sorted(counts.items()):
        judged = sum(n for s, n in c.items() if s not in {"equivalent", "not checked", "skipped"})
        detected = sum(c[s] for s in DETECTED)
        if not judged:
            print(f"{module}: not run")
            continue
        score = 100.0 * detected / judged
        print(f"{module}: {score:.1f} % ({detected}/{judged} killed; {c['equivalent']} equivalent)")
    for name in unexplained:
        print(f"survived: {name}")
    return 1 if unexplained or not counts else 0


if __name__ == "__main__":
    sys.exit(main())
