"""Shared pieces of the benchmark scripts (run as `python benchmarks/NAME.py`)."""

import time


def fmt_table(headers, rows, left=1):
    """The first `left` columns left-aligned, the rest right-aligned."""
    w = [max(len(str(h)), *(len(str(r[i])) for r in rows)) for i, h in enumerate(headers)]

    def fmt(cells):
        return "  ".join(str(c).ljust(x) if i < left else str(c).rjust(x)
                         for i, (c, x) in enumerate(zip(cells, w))).rstrip()

    return "\n".join([fmt(headers), "  ".join("-" * x for x in w)] + [fmt(r) for r in rows])


def time_runs(preset, overrides, repeats):
    """Run `simulate(preset, overrides=...)` `repeats` times; return (end-to-end walls,
    integration walls, the last Result)."""
    from rotordrop.simulate import simulate

    walls, integ = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = simulate(preset, overrides=overrides)
        walls.append(time.perf_counter() - t0)
        integ.append(float(r.dataset.attrs["wall_time_s"]))
    return walls, integ, r
