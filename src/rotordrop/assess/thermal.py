"""Heat: a lumped thermal network of each touchdown bearing, fed by the drop's dissipation
(docs/assessment.md §4).

Per bearing five nodes — journal (the rotor's surface at the bearing, pad included), inner
ring, balls, outer ring, housing — and the ambient at a fixed temperature. The network is
linear, C dθ/dt = −K θ + q(t) with θ = T − T_ambient; q is the friction and damping energy the
integrator accumulated exactly (heat_face, heat_bore, heat_support), split between the bodies
of each contact by the `[thermal]` partition. Over each output interval the energy is spread
uniformly and the network advanced with its exact propagator (the matrix exponential of the
system augmented by the power input and the heat lost to the ambient), so stored + lost =
input to round-off. `HeatNetwork` holds the state: a streamed run feeds it chunk after chunk.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import scipy.linalg
import xarray as xr

from ..bearings.hertz import STEEL
from . import criteria

__all__ = ["NODES", "SOURCES", "Network", "HeatNetwork", "network", "networks", "derive", "checks"]

NODES = ("journal", "inner_ring", "balls", "outer_ring", "housing")
J, IR, BA, OR, H = range(len(NODES))
N_NODES = len(NODES)
#: the cumulative heat inputs of a result dataset, J per bearing (docs/dev/contracts.md)
SOURCES = ("heat_face", "heat_bore", "heat_support")
#: nodes judged against limits.temperature_steel and limits.temperature_grease
STEEL_NODES = ("journal", "inner_ring", "balls", "outer_ring")
GREASE_NODES = ("inner_ring", "outer_ring")
#: relative resolution of the interval lengths that share one propagator
_H_DIGITS = 12


@dataclass(frozen=True)
class Network:
    """One bearing's network (SI): capacities m c [J/K], node-to-node conductances [W/K]
    (symmetric, zero diagonal), conductances to the ambient [W/K], the partition of the heat
    sources (columns: SOURCES) over the nodes (rows; each column sums to 1), and the internal
    clearance each node's rise takes up [m/K] (`growth`; none: zeros)."""

    capacity: np.ndarray
    conductance: np.ndarray
    to_ambient: np.ndarray
    partition: np.ndarray
    growth: np.ndarray | None = None

    def __post_init__(self):
        if np.any(self.capacity <= 0):
            raise ValueError(f"every node needs a positive heat capacity, got {self.capacity}")
        if not np.allclose(self.partition.sum(axis=0), 1.0, rtol=0, atol=1e-12):
            raise ValueError(f"each heat source must be split completely, got {self.partition}")

    def propagator(self, h: float) -> tuple[np.ndarray, np.ndarray]:
        """(Φ, Γ) of the augmented state z = (θ, E_lost) over an interval h with the source
        energies e spread uniformly over it: z(t + h) = Φ z(t) + Γ e, exactly.

        dz/dt = M z + N e/h with M = [[−C⁻¹K, 0], [gᵀ, 0]] (g: the ambient conductances) and
        N = [C⁻¹ P; 0]; Φ = exp(M h), Γ = (1/h)∫₀ʰ exp(M s) ds N: both blocks of one matrix
        exponential exp([[M h, N], [0, 0]]) (Van Loan). At h = 0, Γ = N: the energy is
        stored at once."""
        k = np.diag(self.conductance.sum(axis=1) + self.to_ambient) - self.conductance
        m, s = self.capacity.size, self.partition.shape[1]
        n = m + 1
        big = np.zeros((n + s, n + s))
        big[:m, :m] = -k / self.capacity[:, None] * h
        big[m, :m] = self.to_ambient * h
        big[:m, n:] = self.partition / self.capacity[:, None]
        e = scipy.linalg.expm(big)
        return e[:n, :n], e[:n, n:]

    def clearance_loss(self, z: np.ndarray) -> np.ndarray:
        """Diametral internal clearance taken up by thermal growth [m] of states z."""
        g = np.zeros(self.capacity.size) if self.growth is None else self.growth
        return z[..., :-1] @ g

    def stored(self, z: np.ndarray) -> np.ndarray:
        """Heat stored above the ambient, Σ C θ [J], of states z (…, nodes + 1)."""
        return z[..., :-1] @ self.capacity


def _quantise(h: np.ndarray) -> np.ndarray:
    """Interval lengths rounded to _H_DIGITS significant digits (zero stays zero): a uniform
    output grid's round-off jitter then shares one propagator."""
    out = np.zeros_like(h)
    pos = h > 0
    scale = 10.0 ** (np.floor(np.log10(h[pos])) - (_H_DIGITS - 1))
    out[pos] = np.round(h[pos] / scale) * scale
    return out


@numba.njit(cache=True)
def _march(phis, gams, which, z0, de, out):
    """out[i] = Φ_k out[i−1] + Γ_k de[i] with k = which[i], out[−1] = z0 (one bearing)."""
    n, m = z0.shape[0], de.shape[1]
    z = z0.copy()
    zn = np.empty(n)
    for i in range(de.shape[0]):
        k = which[i]
        for r in range(n):
            acc = 0.0
            for c in range(n):
                acc += phis[k, r, c] * z[c]
            for c in range(m):
                acc += gams[k, r, c] * de[i, c]
            zn[r] = acc
        z[:] = zn
        out[i] = z


class HeatNetwork:
    """The thermal state of every bearing, advanced sample by sample over a run that may come
    in chunks: `advance(t, heat)` takes a chunk's times and cumulative heat inputs and returns
    the node temperatures, heat stored, heat lost and audit residual at those samples. Memory
    is the chunk's; the state between chunks is one vector per bearing."""

    def __init__(self, nets: list[Network], ambient: float):
        self.nets = nets
        self.ambient = float(ambient)
        self.nodes, self.sources = nets[0].partition.shape
        self.z = np.zeros((len(nets), self.nodes + 1))
        self.t_last: float | None = None
        self.e_last = np.zeros((len(nets), self.sources))
        self.e_first: np.ndarray | None = None
        self._cache: list[dict[float, tuple[np.ndarray, np.ndarray]]] = [{} for _ in nets]

    def _steps(self, b: int, h: np.ndarray):
        """Stacked propagators of bearing b for the interval lengths h, and which one each uses."""
        uniq, which = np.unique(_quantise(h), return_inverse=True)
        cache = self._cache[b]
        for u in uniq:
            if u not in cache:
                cache[u] = self.nets[b].propagator(max(float(u), 0.0))
        if not uniq.size:
            return (
                np.zeros((0, self.nodes + 1, self.nodes + 1)),
                np.zeros((0, self.nodes + 1, self.sources)),
                which,
            )
        phis = np.stack([cache[u][0] for u in uniq])
        gams = np.stack([cache[u][1] for u in uniq])
        return phis, gams, which.astype(np.int64)

    def advance(self, t, heat) -> dict[str, np.ndarray]:
        """t (n,) [s], heat (n, bearing, source) cumulative [J] → temperature (n, bearing, node)
        [K], heat_stored, heat_lost, heat_residual (n, bearing) [J]. The first sample of the
        first chunk is the start: every node at the ambient, nothing stored."""
        t = np.asarray(t, dtype=float)
        heat = np.asarray(heat, dtype=float)
        n, nb = t.size, len(self.nets)
        if heat.shape != (n, nb, self.sources):
            raise ValueError(
                f"heat must be (time, bearing, source) = {(n, nb, self.sources)}, got {heat.shape}"
            )
        z = np.empty((n, nb, self.nodes + 1))
        if n == 0:
            return self._outputs(z, heat)
        if self.t_last is None:
            self.t_last, self.e_last, self.e_first = t[0], heat[0].copy(), heat[0].copy()
        h = np.diff(np.concatenate(([self.t_last], t)))
        de = np.diff(np.concatenate((self.e_last[None], heat)), axis=0)
        if np.any(h < 0):
            raise ValueError("the samples' times must not go back")
        # a non-finite input (a failing integration's last samples) makes this and every later
        # state NaN: the valid part stays as it was
        for b in range(nb):
            phis, gams, which = self._steps(b, h)
            out = np.empty((n, self.nodes + 1))
            _march(phis, gams, which, self.z[b], np.ascontiguousarray(de[:, b]), out)
            z[:, b] = out
        self.z = z[-1].copy()
        self.t_last, self.e_last = t[-1], heat[-1].copy()
        return self._outputs(z, heat)

    def _outputs(self, z, heat):
        stored = np.stack([net.stored(z[:, b]) for b, net in enumerate(self.nets)], axis=1)
        lost = z[..., -1]
        first = self.e_first if self.e_first is not None else 0.0
        entered = (heat - first).sum(axis=2)
        return {
            "temperature": self.ambient + z[..., :-1],
            "heat_stored": stored,
            "heat_lost": lost,
            "heat_residual": stored + lost - entered,
            "thermal_clearance_loss": np.stack(
                [net.clearance_loss(z[:, b]) for b, net in enumerate(self.nets)], axis=1
            ),
        }


def _tube_mass(outer: float, inner: float, length: float) -> float:
    return STEEL.rho * math.pi / 4.0 * (outer**2 - max(inner, 0.0) ** 2) * length


def network(tb, th) -> Network:
    """The network of one touchdown bearing (a scenario's `upper` or `lower`) with the
    scenario's `[thermal]` block: every value and its source in docs/assessment.md §4."""
    data = tb.data
    rows = 2 if tb.arrangement == "pair" else 1
    width = rows * data.B
    c_steel = th.specific_heat_steel
    c_ball = c_steel if data.ball_material == "steel" else th.specific_heat_ceramic
    length = th.journal_length if th.journal_length is not None else width
    m_ring = tb.ring_mass if tb.ring_mass is not None else rows * data.ring_mass
    # outer ring: a tube from its shoulder, the inner shoulder d1 mirrored about the pitch circle
    m_outer = _tube_mass(data.D, 2.0 * data.d_m - data.d1, width)
    m_housing = th.housing_mass if th.housing_mass is not None else tb.housing.mass
    capacity = np.array(
        [
            _tube_mass(data.d, data.d - 2.0 * th.journal_depth, length) * c_steel,
            m_ring * c_steel,
            rows * data.Z * data.ball_mass * c_ball,
            m_outer * c_steel,
            m_housing * c_steel,
        ]
    )
    g = np.zeros((N_NODES, N_NODES))
    g[J, IR] = th.journal_ring_conductance
    g[IR, BA] = g[BA, OR] = rows * th.ball_ring_conductance
    g[OR, H] = th.fit_coefficient * math.pi * data.D * width
    g = g + g.T
    ambient = np.zeros(N_NODES)
    ambient[J] = th.journal_convection * math.pi * data.d * length
    ambient[H] = th.housing_convection * th.housing_area
    p = np.zeros((N_NODES, len(SOURCES)))
    p[J, 0], p[IR, 0] = th.partition_face, 1.0 - th.partition_face
    p[J, 1], p[IR, 1] = th.partition_bore, 1.0 - th.partition_bore
    p[IR, 2], p[BA, 2] = th.support_inner, th.support_balls
    p[OR, 2] = 1.0 - th.support_inner - th.support_balls
    # differential expansion across the groove bottoms (docs/assessment.md §4.5): the inner
    # raceway d_m − D_w and the balls grow into the clearance, the outer raceway d_m + D_w out
    a_ball = th.expansion_steel if data.ball_material == "steel" else th.expansion_ceramic
    growth = np.zeros(N_NODES)
    growth[IR] = th.expansion_steel * (data.d_m - data.D_w)
    growth[BA] = 2.0 * a_ball * data.D_w
    growth[OR] = -th.expansion_steel * (data.d_m + data.D_w)
    return Network(capacity, g, ambient, p, growth)


def networks(scenario) -> HeatNetwork:
    """A fresh (ambient) thermal state of the scenario's bearings, in the dataset's order."""
    return HeatNetwork(
        [network(scenario.upper, scenario.thermal), network(scenario.lower, scenario.thermal)],
        scenario.thermal.ambient,
    )


def heat_inputs(ds: xr.Dataset) -> np.ndarray:
    """The cumulative heat inputs of a result dataset, (time, bearing, source) [J]."""
    return np.stack([ds[s].transpose("time", "bearing").values for s in SOURCES], axis=2)


def as_variables(
    out: dict[str, np.ndarray], t, bearings, limit_steel: float
) -> dict[str, xr.DataArray]:
    """The outputs of `HeatNetwork.advance` as registered result variables (the temperature
    with its node coordinate and the steel limit for the figure)."""
    from ..output_registry import data_array

    coords = {"time": t, "bearing": list(bearings)}
    v = {name: data_array(name, data, coords) for name, data in out.items()}
    v["temperature"] = v["temperature"].assign_coords(node=list(NODES))
    v["temperature"].attrs["limit_temperature_steel_K"] = float(limit_steel)
    return v


#: build_dataset writes this module's variables (a streamed run advances the network chunk by
#: chunk); the verdict only judges them (assess/verdict.py)
IN_DATASET = True


def derive(ds: xr.Dataset, scenario) -> dict[str, xr.DataArray]:
    """temperature (time, bearing, node), heat_stored, heat_lost, heat_residual of a run whose
    dataset holds the heat inputs (the verdict-module contract, rotordrop.assess)."""
    t = ds["time"].values
    out = networks(scenario).advance(t, heat_inputs(ds))
    return as_variables(out, t, ds["bearing"].values, scenario.limits.temperature_steel)


def _node_max(temp: xr.DataArray, bearing: str, nodes) -> float:
    """Maximum over time and `nodes` at `bearing`, read chunk by chunk; NaN if never finite."""
    from ..analysis import chunked

    part = temp.sel(bearing=bearing, node=list(nodes)).to_dataset(name="temperature")
    m = chunked.nanmax(part, chunked.series("temperature"))
    return math.nan if m is None else m


def checks(ds: xr.Dataset, scenario) -> list[criteria.Check]:
    """temperature_steel (journal, rings, balls) per bearing, and temperature_grease (rings)
    where limits.temperature_grease is set."""
    temp = ds["temperature"] if "temperature" in ds else derive(ds, scenario)["temperature"]
    lim = scenario.limits
    out = []
    for b in (str(x) for x in temp["bearing"].values):
        out.append(
            criteria.Check(
                "temperature_steel", b, _node_max(temp, b, STEEL_NODES), lim.temperature_steel, "K"
            )
        )
        if lim.temperature_grease is not None:
            out.append(
                criteria.Check(
                    "temperature_grease",
                    b,
                    _node_max(temp, b, GREASE_NODES),
                    lim.temperature_grease,
                    "K",
                )
            )
    return out
