"""The departures table: each place where the simulator departs from the paper, or where the paper
is silent, run both ways at converged numerics, with the reliability (Wilson 95% interval) and the
mean cycle time and birth area (95% intervals by bootstrap over whole founder trees).

Every row is a tree of FOUNDERS founders followed for GENERATIONS generations (the same population
as analysis/convergence.py: seed 7, 8 founders, 3 generations, 1800 s), once with the defaults and
once with the row's alternative. Settings already run with the same scenario are reused.

    protocell-analysis departures [--out runs/departures]      # writes OUT/departures.md
"""

import argparse
import json
from .common import add_out, add_population
from .convergence import base, merged, run_setting

NO_SUPPLY = {"r1_supply": 0.0, "r2_supply": 0.0}
# Without supply the default [initial] (the chemistry's homogeneous steady state) would be g = 0:
# start from Table I's instead.
TABLE_ONE_STEADY_STATE = {"r1": 0.19482, "r2": 0.19482, "g1": 0.54031, "g2": 0.54031, "g0": 0.0}

# (topic, the paper, ours (the default), reason, the alternative's label, its keys)
ROWS = [
    (
        "area law",
        "eq. 17: water enters at Lp (Δp − RT Σσ Δc); dV/dt = ∮ Jw ds (eq. 16)",
        "balanced: the area target doubles with the length in Td",
        "against a pure-water bath eq. 17 doubles the area in ≈ 30 s (model §4)",
        "water law, bath osmolyte 1.3 M",
        {"membrane": {"area_law": '"water"', "bath_osmolyte_m": 1.3}},
    ),
    (
        "area law, slower water",
        "as above",
        "as above",
        "the one region of the water-law map that cycles (scenarios/sweep_water_law.toml)",
        "water law, Lp = 4.1e-10 µm Pa⁻¹ s⁻¹ (Table I / 10), pure-water bath",
        {"membrane": {"area_law": '"water"', "hydraulic_conductivity_um_pa_s": 4.1e-10}},
    ),
    (
        "β = b/Δt",
        "eq. 23 moves a point b·P per time step (Table I b, Δt not given)",
        "β = b / 0.0083 s = 1.89e-7 µm Pa⁻¹ s⁻¹, independent of the numerical step",
        "the displacement must converge as the membrane step shrinks",
        "β = Lp (4.1e-9 µm Pa⁻¹ s⁻¹)",
        {"membrane": {"b_um_pa": 4.1e-9 * 0.0083}},
    ),
    (
        "σ",
        "eqs. 17-19 use σ_j; Table I gives none",
        "σ = 1 for g1, g2; 0 for R1, R2, g0 (model §4)",
        "g1, g2 barely permeate; R and g0 permeate fast",
        "σ = 1 for every species",
        {"membrane": {"reflection": "{ r1 = 1.0, r2 = 1.0, g1 = 1.0, g2 = 1.0, g0 = 1.0 }"}},
    ),
    (
        "osmotic sum",
        "eq. 21 sums RT Δc over all species",
        "Σ σ_j Δc_j (eq. 17's reflected species only)",
        "a permeant solute exerts no lasting osmotic pressure",
        "eq. 21: all species",
        {"membrane": {"osmotic_sum": '"all"'}},
    ),
    (
        "R supply",
        "R10, R20 in eq. 11; the text also says reagents are pumped from the limits of the system",
        "uniform internal supply R10 = R20 = 0.2 M/s (model §2)",
        "a 6 µm disc supplied only from a 0.2 M bath stays homogeneous (model §2)",
        "through the membrane: supply 0, bath R1 = R2 = 0.2 M",
        {"chemistry": NO_SUPPLY, "bath": {"r1": 0.2, "r2": 0.2}, "initial": TABLE_ONE_STEADY_STATE},
    ),
    (
        "R supply, stocked bath",
        "as above",
        "as above",
        "the bath that supplies, through h_R, about what R10 does: h (L/A) c_bath ≈ 0.2 M/s",
        "through the membrane: supply 0, bath R1 = R2 = 4 M",
        {"chemistry": NO_SUPPLY, "bath": {"r1": 4.0, "r2": 4.0}, "initial": TABLE_ONE_STEADY_STATE},
    ),
    (
        "solute flux",
        "eqs. 18-19: Patlak's flux with the Péclet number of the water flux",
        "eqs. 18-19, Jw = the membrane's normal velocity",
        "(none: this is the paper) — the row measures what eqs. 18-19 change",
        "eq. 13 alone, h·Δc",
        {"membrane": {"solute_flux": '"diffusive"'}},
    ),
    (
        "neck criterion",
        "\"the narrow membrane division is a singularity and must be specifically introduced\"",
        "two points > L/4 apart along the contour closer than 1.0 µm (2 dx)",
        "the paper gives no criterion; model §5",
        "threshold 0.5 µm (1 dx)",
        {"division": {"neck_threshold_um": 0.5}},
    ),
    (
        "daughter length",
        "eq. 15 for each daughter; silent on the cut",
        "the inherited membrane (contour minus the closing segment)",
        "lipid is conserved at the cut; the closing segment is new",
        "the whole contour (model §5 as written)",
        {"division": {"daughter_length": '"contour"'}},
    ),
    (
        "tension law",
        "eq. 15 fixes L(t) (Fig. 7e); how the membrane holds it is not given",
        "a tension 100 µm²/s × (L − L*)/L* when L runs ahead (one-sided)",
        "calibrated (docs/departures.md, calibration)",
        "two-sided: a bounded stretch of 0.5 µm²/s when L lags",
        {"membrane": {"max_stretch_um2_s": 0.5}},
    ),
    (
        "smoothing",
        "none",
        "pressure smoothed along the contour over σ = 0.4 µm",
        "the lattice samples the pressure at dx; model §4",
        "no smoothing",
        {"membrane": {"pressure_smoothing_um": 0.0}},
    ),
    (
        "translation removal",
        "none",
        "the rigid translation is removed from the pressure-driven velocity",
        "otherwise the cell drifts and becomes a sausage (model §4)",
        "translation kept",
        {"membrane": {"remove_translation": "false"}},
    ),
    (
        "mechanics",
        "Table I: γ0 = 1.98 Pa cm, κ = 1.34e-19 Pa cm³",
        "Table I",
        "(none: this is the paper) — the row measures the earlier defaults",
        "γ0 = 10 Pa µm, κ = 0.1 Pa µm³ (the defaults before Table I)",
        {"membrane": {"surface_tension_pa_um": 10.0, "bending_pa_um3": 0.1}},
    ),
]


def cell(r):
    lo, hi = r["reliability_ci"]
    rel = f"{r['divided']}/{r['ended']} = {r['reliability']:.2f} ({lo:.2f}-{hi:.2f})"
    if r["divided"] < 2:
        return rel, "–", "–"
    cyc = f"{r['cycle_mean']:.0f} [{r['cycle_ci'][0]:.0f}, {r['cycle_ci'][1]:.0f}]"
    area = f"{r['birth_area_mean']:.2f} [{r['birth_area_ci'][0]:.2f}, {r['birth_area_ci'][1]:.2f}]"
    return rel, cyc, area


def markdown(default, rows):
    rel, cyc, area = cell(default)
    out = (
        f"Defaults: reliability {rel}, cycle {cyc} s, birth area {area} µm² "
        f"({default['ended']} ended cycles).\n\n"
        "| topic | the paper | ours (default) | why | alternative | reliability (95% CI) "
        "| cycle, s [95% CI] | birth area, µm² [95% CI] | other fates |\n"
        "|---|---|---|---|---|---|---|---|---|\n"
    )
    for (topic, paper, ours, why, alt, _), r in rows:
        rel, cyc, area = cell(r)
        fails = ", ".join(f"{n} {f}" for f, n in sorted(r["fates"].items()) if f != "divided") or "–"
        out += f"| {topic} | {paper} | {ours} | {why} | {alt} | {rel} | {cyc} | {area} | {fails} |\n"
    return out


def add_arguments(ap: argparse.ArgumentParser) -> None:
    add_out(ap, "runs/departures")
    add_population(ap, founders=8, generations=3, t_end=1800.0)
    ap.add_argument("--only", help="comma-separated topics to run [default: all]")


def main(args: argparse.Namespace) -> int:
    tables = base(args.scenario_seed, args.founders, args.generations, args.t_end)
    default = run_setting(args.binary, args.out, "default", tables, args.threads)
    print("default", {k: default[k] for k in ("divided", "ended", "cycle_mean")}, flush=True)
    chosen = [r for r in ROWS if not args.only or r[0] in args.only.split(",")]
    results = []
    for row in chosen:
        slug = row[0].replace(" ", "_").replace("=", "").replace("/", "_").replace("β", "beta")
        r = run_setting(args.binary, args.out, slug, merged(tables, row[5]), args.threads)
        print(row[0], {k: r[k] for k in ("divided", "ended", "cycle_mean", "fates")}, flush=True)
        results.append((row, r))
    text = markdown(default, results)
    (args.out / "departures.md").write_text(text)
    (args.out / "departures.json").write_text(
        json.dumps({"default": default, "rows": {row[0]: r for row, r in results}}, indent=1, default=str)
    )
    print(text)
    return 0
