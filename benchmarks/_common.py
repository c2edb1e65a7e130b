"""Plain fixed-width tables for the benchmark scripts (run as `python benchmarks/NAME.py`)."""


def fmt_table(headers, rows, left=1):
    """The first `left` columns left-aligned, the rest right-aligned."""
    w = [max(len(str(h)), *(len(str(r[i])) for r in rows)) for i, h in enumerate(headers)]

    def fmt(cells):
        return "  ".join(str(c).ljust(x) if i < left else str(c).rjust(x)
                         for i, (c, x) in enumerate(zip(cells, w))).rstrip()

    return "\n".join([fmt(headers), "  ".join("-" * x for x in w)] + [fmt(r) for r in rows])
