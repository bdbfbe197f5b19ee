"""Self instruction counts (callgrind's Ir) per function and per object file, read from
callgrind's output files: the splits that bench-orchestrator.py and bench-sweep.py print
under --callgrind.

callgrind_annotate groups functions by name, so a function that two FMU libraries both
export (fmi2DoStep, fmi2GetReal...) is shown as one; this reader keeps each (object,
function) pair apart. It sums the cost lines that follow a `fn=` line (the function's
own instructions) and skips the line after each `calls=` (the callee's inclusive cost,
counted where the callee's own lines are). The sum over all pairs is checked against
the file's `totals:`.
"""

import re
from collections import Counter
from pathlib import Path

#: The folder an FMU archive was unpacked into (its name differs from run to run).
UNPACKED = re.compile(r"/tmp/exo-cosim-fmu-[^/]+/")

_NAMED = re.compile(r"(c?)(ob|fn)=\((\d+)\)(?: (.*))?$")


def self_costs(path: Path) -> Counter:
    """{(object, function): self Ir} of one callgrind output file."""
    names = {"ob": {}, "fn": {}}
    ob = fn = None
    after_calls = False
    costs = Counter()
    total = None
    for line in Path(path).read_text(errors="replace").splitlines():
        if not line:
            continue
        if line[0].isdigit() or line[0] in "+-*":
            if after_calls:
                after_calls = False
            elif fn is not None:
                parts = line.split()
                if len(parts) > 1:
                    costs[(ob, fn)] += int(parts[1])
            continue
        m = _NAMED.match(line)
        if m:
            callee, kind, ident, name = m.groups()
            if name is not None:
                names[kind][ident] = UNPACKED.sub("", name.strip())
            if not callee:
                if kind == "ob":
                    ob = names["ob"].get(ident)
                else:
                    fn = names["fn"].get(ident)
        elif line.startswith("calls="):
            after_calls = True
        elif line.startswith(("totals:", "summary:")):
            total = int(line.split()[1])
    if total is not None and sum(costs.values()) != total:
        raise SystemExit(f"callgrind_costs: {path}: the self costs sum to "
                         f"{sum(costs.values())}, not the file's total {total}")
    return costs


def costs_of(paths) -> Counter:
    """The self costs of several files (the threads of one run) added up."""
    out = Counter()
    for p in paths:
        out.update(self_costs(p))
    return out


def per_function(long: Counter, short: Counter, per: float, top: int, floor: float = 1.0):
    """Lines `  cost  function  [object]` of the difference long - short divided by
    `per`, largest first, at most `top` lines and only costs of at least `floor`."""
    diff = {k: (long[k] - short.get(k, 0)) / per for k in long}
    rows = sorted(((v, k) for k, v in diff.items() if v >= floor), reverse=True)[:top]
    return [f"  {v:10.1f}  {fn}  [{Path(ob).name if ob else '?'}]" for v, (ob, fn) in rows]


def per_object(long: Counter, short: Counter, per: float):
    """{object file name: (long - short) / per}, summed over its functions."""
    out = Counter()
    for (ob, _), v in long.items():
        out[Path(ob).name if ob else "?"] += v
    for (ob, _), v in short.items():
        out[Path(ob).name if ob else "?"] -= v
    return {k: v / per for k, v in out.items()}
