"""Reading a result chunk by chunk: the figures of long runs in bounded memory (docs/coastdown.md,
"Memory"); the block reader is `rotordrop.analysis.chunked`'s, which the summary and the verdict
share."""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..analysis.chunked import CHUNK_SAMPLES, read_chunks

__all__ = ["CHUNK_SAMPLES", "read_chunks", "stride", "thinned", "time_span"]


def stride(n: int, max_samples: int) -> int:
    """Every how many samples a run of `n` is drawn so that at most `max_samples` remain."""
    return max(1, -(-n // max_samples))


def time_span(ds: xr.Dataset) -> tuple[float, float]:
    """The first and last time of the run (NaN, NaN without samples), reading two samples."""
    n = ds.sizes.get("time", 0)
    if not n:
        return np.nan, np.nan
    return float(ds["time"][0].values), float(ds["time"][n - 1].values)


def thinned(ds: xr.Dataset, max_samples: int, names=None, peaks=()) -> xr.Dataset:
    """`ds` with at most `max_samples` samples, in memory: every k-th sample (k = `stride`) of
    the variables `names` along time (None: all), and of those in `peaks` the largest finite
    value of the k samples each one stands for (a peak a stride would skip stays in the figure).
    Read one variable and one block at a time, in whole blocks (contiguous reads of a lazily
    opened results.nc); `ds[names]` itself when it is short enough."""
    n = ds.sizes.get("time", 0)
    k = stride(n, max_samples)
    names = [v for v in (ds.data_vars if names is None else names) if v in ds.variables]
    if k == 1:
        return ds[names]
    size = k * max(1, CHUNK_SAMPLES // k)  # blocks hold whole strides
    timed = [v for v in names if "time" in ds[v].dims]
    columns = {}
    for v in ["time", *timed]:  # one variable at a time: a block of all of them is ~100 MB
        column = ds[v].variable.transpose("time", ...)
        parts = []
        for lo in range(0, n, size):
            a = np.asarray(column[lo : lo + size].values, dtype=float)
            # copied: a view of every k-th sample would keep the whole block
            parts.append(_window_max(a, k) if v in peaks else a[::k].copy())
        columns[v] = parts
    data = {}
    for v in names:
        dims = ds[v].dims
        if "time" not in dims:
            data[v] = ds[v].load()
            continue
        values = np.concatenate(columns[v])
        if v not in peaks:  # read as floats: back to the stored type (the regime codes)
            values = values.astype(ds[v].dtype)
        order = ("time", *(d for d in dims if d != "time"))
        data[v] = xr.Variable(order, values, ds[v].attrs).transpose(*dims)
    coords = {c: ds[c].load() for c in ds.coords if c != "time" and "time" not in ds[c].dims}
    time = xr.Variable("time", np.concatenate(columns["time"]), ds["time"].attrs)
    return xr.Dataset(data, coords={**coords, "time": time}, attrs=ds.attrs)


def _window_max(a: np.ndarray, k: int) -> np.ndarray:
    """The largest finite value of each run of k samples along the first axis (NaN if none)."""
    m = -(-a.shape[0] // k)
    padded = np.full((m * k, *a.shape[1:]), np.nan)
    padded[: a.shape[0]] = a
    blocks = padded.reshape(m, k, *a.shape[1:])
    finite = np.isfinite(blocks).any(axis=1)
    out = np.full((m, *a.shape[1:]), np.nan)
    out[finite] = np.nanmax(np.where(np.isfinite(blocks), blocks, -np.inf), axis=1)[finite]
    return out
