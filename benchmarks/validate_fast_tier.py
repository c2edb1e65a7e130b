"""The fast tier against a tight reference on the validation set (docs/solver.md §5).

    python benchmarks/validate_fast_tier.py                  # every scenario (~7 min on 2 cores)
    python benchmarks/validate_fast_tier.py --only "rigid supports"
    python benchmarks/validate_fast_tier.py --set solver.rtol=1e-7   # try other fast settings
    python benchmarks/validate_fast_tier.py --markdown table.md

Per scenario and metric: the fast tier's value, the reference's (dopri5, rtol 1e-8, atol 1e-11),
the fast tier's error, and the spread between the reference and a tenfold tighter one; a
metric whose spread exceeds the 2 % target is chaotic (marked *) and left out of the claim.
"""

from __future__ import annotations

import argparse
import json

from _common import fmt_table  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

from rotordrop.scenario import parse_override
from rotordrop.validation import SCENARIOS, TABLE_HEAD, claim_text, compare, table_rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append", help="scenario name (repeatable)")
    ap.add_argument("--set", action="append", default=[], help="fast-tier override path=value")
    ap.add_argument("--markdown", help="also write the table as markdown")
    ap.add_argument("--json", help="also write the raw results")
    a = ap.parse_args(argv)
    fast = dict(parse_override(kv) for kv in a.set)  # as the CLI reads --set
    results = [compare(name, fast) for name in (a.only or SCENARIOS)]
    head = list(TABLE_HEAD)
    rows = [row for res in results for row in table_rows(res)]
    print(fmt_table(head, rows))
    print()
    for res in results:
        print(f"  {res['scenario']}: {claim_text(res)}")
    if a.markdown:
        with open(a.markdown, "w") as fh:
            fh.write("| " + " | ".join(head) + " |\n|" + "---|" * len(head) + "\n")
            fh.writelines("| " + " | ".join(r) + " |\n" for r in rows)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(results, fh, indent=1)


if __name__ == "__main__":
    main()
