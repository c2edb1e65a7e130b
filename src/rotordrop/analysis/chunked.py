"""Reductions over time of a result read chunk by chunk: the post-processing of a run of any
duration in bounded memory (docs/coastdown.md, "Memory").

A streamed results.nc is read lazily; :func:`fold` reads CHUNK_SAMPLES samples of the variables
it is given at a time and carries a state from block to block, so no whole series is ever in
memory. The reductions the summary and the verdict need (maximum, minimum, last finite value,
first sample that meets a condition, trapezoidal time mean) are folds; the classifiers with
windows (whirl regime, runaway) read their blocks with an overlap (`margin`). A dataset held in
memory is reduced the same way, so both paths give the same numbers (tests/test_chunked.py).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

__all__ = [
    "CHUNK_SAMPLES",
    "read_chunks",
    "fold",
    "Of",
    "series",
    "nanmax",
    "nanmin",
    "last",
    "first_index",
    "at",
    "time_mean",
    "block_size",
    "blockwise",
    "time_chunks",
]

#: samples read at a time (under a MB per variable and bearing); tests make it tiny
CHUNK_SAMPLES = 25_000


def read_chunks(ds: xr.Dataset, names, size: int | None = None, margin: int = 0):
    """Yield (start, stop, block): samples [start, stop) of the run, `block` mapping each of
    `names` to its values over [start - margin, stop + margin) clipped to the run, time first
    (also 'time', 'start' and 'offset', the index of `start` within the block). Only one block
    is in memory at a time: a lazily opened results.nc is read block by block."""
    size = size or CHUNK_SAMPLES
    n = ds.sizes["time"]
    columns = {name: ds[name].variable.transpose("time", ...) for name in names}
    time = ds["time"].variable
    for start in range(0, n, size):
        stop = min(start + size, n)
        lo, hi = max(0, start - margin), min(n, stop + margin)
        block = {name: np.asarray(v[lo:hi].values, dtype=float) for name, v in columns.items()}
        block["time"] = np.asarray(time[lo:hi].values, dtype=float)
        block["start"], block["offset"] = start, start - lo
        yield start, stop, block


def fold(
    ds: xr.Dataset,
    names,
    step,
    state=None,
    start: int = 0,
    stop: int | None = None,
    margin: int = 0,
):
    """`state = step(state, block)` over the blocks of samples [start, stop) of `ds` (see
    :func:`read_chunks`; block['start'] counts from `start`); the final state. The one loop
    over chunks every reduction below and in the verdict modules shares."""
    part = ds.isel(time=slice(start, stop)) if (start or stop is not None) else ds
    for _, _, block in read_chunks(part, names, margin=margin):
        state = step(state, block)
    return state


class Of:
    """A function of a block, `fn(block)` -> array over its samples, and the variables it
    reads (`names`)."""

    def __init__(self, names, fn):
        self.names, self.fn = tuple(names), fn

    def __call__(self, block):
        return self.fn(block)


def series(name, b=None) -> Of:
    """The values of `name` over time, at bearing index `b` (None: as read)."""
    return Of([name], lambda block: block[name] if b is None else block[name][:, b])


def _pick(better):
    return lambda a, b: b if a is None else (a if b is None else better(a, b))


def _extreme(reduce, better):
    def extreme(ds, f: Of, start: int = 0, stop: int | None = None):
        """Over samples [start, stop) (and any other dims) of `f`: the extreme of its finite
        values, None if there are none."""

        def step(acc, block):
            a = np.asarray(f(block), dtype=float)
            a = a[np.isfinite(a)]
            return _pick(better)(acc, float(reduce(a)) if a.size else None)

        return fold(ds, f.names, step, start=start, stop=stop)

    return extreme


nanmax = _extreme(np.max, max)
nanmin = _extreme(np.min, min)


def last(ds, f: Of):
    """The last finite value of `f` over time, None if none."""

    def step(acc, block):
        a = np.asarray(f(block), dtype=float)
        ok = np.flatnonzero(np.isfinite(a))
        return float(a[ok[-1]]) if ok.size else acc

    return fold(ds, f.names, step)


def first_index(ds, test: Of, start: int = 0):
    """Index (into ds) of the first sample from `start` on where `test` (a boolean array over
    the block) is true, None if never. Stops reading at the block that holds it."""
    part = ds.isel(time=slice(start, None)) if start else ds
    for lo, _, block in read_chunks(part, test.names):
        hit = np.flatnonzero(test(block))
        if hit.size:
            return start + lo + int(hit[0])
    return None


def at(ds, f: Of, i: int):
    """`f` at sample i."""
    ((_, _, block),) = read_chunks(ds.isel(time=slice(i, i + 1)), f.names)
    return np.asarray(f(block))[0]


def time_mean(ds, f: Of, t_from=None):
    """Trapezoidal time average of `f` over its finite samples with t >= t_from (None: all):
    consecutive finite samples are joined, across gaps and blocks. The single sample's value if
    only one, None if none or no time span."""

    def step(s, block):
        t = block["time"]
        v = np.asarray(f(block), dtype=float)
        m = np.isfinite(v) & np.isfinite(t)
        if t_from is not None:
            m &= t >= t_from - 1e-12 * max(1.0, abs(t_from))
        tt, ff = t[m], v[m]
        if not tt.size:
            return s
        if s is None:
            s = {"first": (tt[0], ff[0]), "area": 0.0, "n": 0}
        else:  # the segment from the last sample of the blocks before
            tt, ff = np.concatenate(([s["last"][0]], tt)), np.concatenate(([s["last"][1]], ff))
        s["area"] += float(np.sum(0.5 * (ff[1:] + ff[:-1]) * np.diff(tt)))
        s["n"] += int(m.sum())
        s["last"] = (tt[-1], ff[-1])
        return s

    s = fold(ds, f.names, step)
    if s is None:
        return None
    (t0, f0), (t1, _) = s["first"], s["last"]
    if s["n"] < 2 or t1 <= t0:
        return float(f0) if s["n"] == 1 else None
    return float(s["area"] / (t1 - t0))


def time_chunks(ds: xr.Dataset):
    """The dask chunks along time of a lazily read dataset (of its first lazy series), None for
    a dataset in memory."""
    for v in ds.variables.values():
        if v.chunks is not None and "time" in v.dims:
            return v.chunksizes["time"]
    return None


def block_size(ds: xr.Dataset) -> int:
    """The samples per block of `blockwise`: the dataset's own dask chunks along time when it is
    read lazily, CHUNK_SAMPLES in memory. A pass that must see the same blocks (a carry per
    block) reads with this size."""
    chunks = time_chunks(ds)
    return chunks[0] if chunks and ds.sizes["time"] else CHUNK_SAMPLES


def blockwise(ds: xr.Dataset, part, shape: tuple = (), dtype=float):
    """A series over the samples of `ds`, built block by block: `part(k, start, stop)` returns
    block k, samples [start, stop), as an array of shape (stop - start, *shape). On a lazily
    read (dask) dataset the series is lazy, one task per block of the dataset's own chunks,
    computed where it is written (so no whole series is ever in memory; dask is imported only
    then), a block reading the dataset inside its task on dask's synchronous scheduler; on a
    dataset in memory it is computed now, CHUNK_SAMPLES at a time."""
    n, lazy, size = ds.sizes["time"], time_chunks(ds) is not None, block_size(ds)
    bounds = [(k, s, min(n, s + size)) for k, s in enumerate(range(0, n, size))]
    if not bounds:
        return np.zeros((0, *shape), dtype)
    if not lazy:
        return np.concatenate([part(*kb) for kb in bounds])
    import dask
    import dask.array as dsa

    def task(k, start, stop):
        with dask.config.set(scheduler="synchronous"):  # a lazy dataset read inside a task
            return part(k, start, stop)

    pieces = [
        dsa.from_delayed(dask.delayed(task)(*kb), (kb[2] - kb[1], *shape), dtype) for kb in bounds
    ]
    return dsa.concatenate(pieces)
