"""Steps and energy residual against `solver.energy_rtol` (docs/solver.md §5.1, the table).

    python benchmarks/energy_rtol_sweep.py      # ~1.5 min on 2 cores; a markdown table on stdout

The shipped tier (rosw) on the two drop presets and two scenarios of the validation set (the
synchronous tilted start, the first 2 s of the coast-down), with the audit off and at five
values of `solver.energy_rtol`. Each cell: accepted steps, energy residual / dissipated.
"""

from rotordrop.scenario import load_scenario
from rotordrop.simulate import simulate
from rotordrop.validation import SCENARIOS

CASES = {
    "Pang2023": ("Pang2023", {}),
    "Pang2023-centric": ("Pang2023-centric", {}),
    "tilted, synchronous": SCENARIOS["tilted, synchronous start"],
    "coast-down, 2 s": SCENARIOS["coast-down, first 2 s"],
}
VALUES = (None, 1e-2, 5e-3, 3e-3, 2e-3, 1.5e-3)
SHIPPED = load_scenario("Pang2023").solver.energy_rtol  # the drop presets' value, marked in bold


def _cell(preset: str, overrides: dict, energy_rtol: float | None) -> str:
    s = simulate(preset, overrides={**overrides, "solver.energy_rtol": energy_rtol}).summary
    residual = f"{s['energy_residual_relative']:.1e}".replace("e-0", "e-")
    return f"{s['solver_steps']:,}".replace(",", " ") + f", {residual}"


def main() -> None:
    print("| energy_rtol | " + " | ".join(CASES) + " |")
    print("|---|" + "---|" * len(CASES))
    for value in VALUES:
        label = "off" if value is None else f"{value:.1e}".replace(".0e", "e").replace("e-0", "e-")
        label = f"**{label}**" if value == SHIPPED else label
        cells = [_cell(preset, ov, value) for preset, ov in CASES.values()]
        print(f"| {label} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
