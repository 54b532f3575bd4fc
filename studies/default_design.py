"""The default design on plants that are not the seed's: the plant-aware rule and its margin floor.

A seeded family of actuator plants (``studies/_plant_family.py``: the physical model redrawn,
rational fits of 2-8 poles, coupled 2 x 2 physical pairs; bandwidths 5-100 Hz, delays 0-10 ms,
rates 512-4096 Hz) is designed twice: with the seed's settings as they are, and with the
default design (``rths_design.design.defaults``: the rule, the NCF margin floor, the check over
the default plant set). Per plant the report gives the final-loop NCF margin, the worst spectral
radius of the sampled tracking loop over the set, the loop margins and the chirp E_T, or the
reason the default design exits. The seed's three plants (eqs. 6.14, 6.17, 8.4) are compared
with their seed designs.
"""

from __future__ import annotations

from pathlib import Path

import control
import numpy as np

from rths_design.design import MIN_MARGIN, chirp_tracking_error, default_design
from rths_design.design.robustness import DEFAULT_SET_LABEL, robustness
from rths_design.exceptions import NumericalError
from rths_design.io import load_system
from rths_design.plants import Model
from rths_design.plotting import pyplot
from rths_design.signals import chirp
from rths_design.synthesis import loopshape

from ._plant_family import plant_family
from ._report import save_figure, write_page

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: The family's size (the issue asks for at least 30) and, in the quick run, its first plants.
FAMILY_SIZE, QUICK_SIZE = 32, 3
#: The seed's plants, with the target each was designed for in the seed.
SEED_PLANTS = (("eq. (6.14)", "spring_eq6_14.toml", None), ("eq. (6.17)", "frame_eq6_17.toml", None),
               ("eq. (8.4)", "two_floor_eq8_4.toml", "target_eq8_5.toml"))


def _pack(model: Model):
    S = control.ss(model.G)
    return S.A, S.B, S.C, S.D, tuple(float(x) for x in model.delays)


def _unpack(packed) -> Model:
    A, B, C, D, delays = packed
    G = control.ss(A, B, C, D)
    return Model(G, input_delay=delays if len(delays) > 1 else delays[0])


def _one(job):
    """Both designs of one plant: the seed's settings and the default; numbers only (picklable)."""
    packed, fs = job
    model = _unpack(packed)
    out = {}
    try:
        d = loopshape(model, fs=fs)
        r = robustness(model, d)
        out["seed"] = {"margin": r.margin, "rho": r.worst_spectral_radius}
    except NumericalError as e:
        out["seed"] = {"failure": str(e)}
    try:
        dd = default_design(model, fs=fs)
        r = dd.robustness
        out["default"] = {"margin": r.margin, "rho": r.worst_spectral_radius, "e_t": dd.e_t,
                          "gm_db": min(x["gain_margin_db"] for x in r.loops),
                          "pm_deg": min(x["phase_margin_deg"] for x in r.loops),
                          "f_b": dd.settings.get("bandwidth_hz"), "filter": dd.settings.get("filter_cutoff_hz"),
                          "bound": dd.rule.bound, "plant_bw": dd.features.bandwidth_hz,
                          "candidates": len(dd.tried)}
    except NumericalError as e:
        out["default"] = {"failure": str(e)}
    return out


def run(out_dir: Path, quick: bool = False, executor=None) -> dict:
    """Design the family and the seed's plants; write ``out_dir/default_design/``."""
    out = Path(out_dir) / "default_design"
    out.mkdir(parents=True, exist_ok=True)
    plants, rejected = plant_family(QUICK_SIZE if quick else FAMILY_SIZE)     # the same first plants
    jobs = [(_pack(p.model), p.fs) for p in plants]
    results = list(executor.map(_one, jobs) if executor is not None else map(_one, jobs))
    rows, table = [], []
    for p, r in zip(plants, results):
        S = control.ss(p.model.G)
        d, s = r["default"], r["seed"]
        seed_txt = (f"margin {s['margin']:.3f}, set rho {s['rho']:.4f}" if "failure" not in s
                    else "fails: " + s["failure"].split(":")[0])
        if "failure" in d:
            ours = "exits (numerical failure): " + d["failure"]
        else:
            filt = "none" if d["filter"] is None else f"{d['filter']:.3g} Hz"
            ours = (f"margin {d['margin']:.3f}, set rho {d['rho']:.4f}, GM {d['gm_db']:.2f} dB, PM "
                    f"{d['pm_deg']:.1f} deg, E_T {d['e_t']:.1f}% (f_b {d['f_b']:.3g} Hz, filter {filt})")
        table.append((p, S, r))
        delays = ", ".join(f"{1e3 * x:.2f}" for x in p.model.delays)
        rows.append((f"{p.name} ({p.kind}, {S.nstates} states, {S.ninputs} x {S.noutputs}, {p.fs:g} Hz, "
                     f"delay {delays} ms)", seed_txt, ours, p.note))
    ok = [r["default"] for _, _, r in table if "failure" not in r["default"]]
    passed = [d for d in ok if d["margin"] >= MIN_MARGIN and d["rho"] < 1.0]
    seed_ok = [r["seed"] for _, _, r in table if "failure" not in r["seed"] and r["seed"]["margin"] >= MIN_MARGIN
               and r["seed"]["rho"] < 1.0]
    summary = [("family: plants designed by the default / exited with a reason", "",
                f"{len(ok)} / {len(table) - len(ok)} of {len(table)}",
                f"{rejected} unstable or misfitted draws redrawn"),
               (f"family: default designs with NCF margin >= {MIN_MARGIN:g} and a loop stable over the set", "",
                f"{len(passed)} of {len(ok)}", DEFAULT_SET_LABEL),
               ("family: the seed's settings meeting the same", "", f"{len(seed_ok)} of {len(table)}",
                "the rest fail their own verification or the floor or the set")]
    seed_rows, seed_numbers = _seed_plants()
    figs = [save_figure(_figure(table), out / "default_design.png")]
    report = out / "README.md"
    write_page(report, "The default design on plants that are not the seed's",
               "python -m studies default_design" + (" --quick" if quick else ""), summary + seed_rows + rows,
               figs,
               notes=["Seed column of the family rows: the seed's settings on that plant (margin, worst spectral "
                      "radius over the default set) or the check that refuses them.",
                      "E_T: the seed's chirp on the plant with its delays; a pure delay costs E_T that no causal "
                      "controller recovers, so the delayed plants' E_T is large whatever the design."])
    return {"report": str(report), "family": [r for _, _, r in table], "seed_plants": seed_numbers,
            "size": len(table), "rejected": rejected}


def _seed_plants():
    """Default against seed settings on eqs. (6.14), (6.17), (8.4)."""
    rows, numbers = [], {}
    for label, name, target in SEED_PLANTS:
        G = load_system(EXAMPLES / name)
        Gd = load_system(EXAMPLES / target, "target") if target else None
        seed = loopshape(G, Gd)
        rs = robustness(G, seed)
        e_seed = chirp_tracking_error(G, seed.discrete, chirp()[1])
        dd = default_design(G)
        r = dd.robustness
        numbers[label] = {"seed_e_t": e_seed, "default_e_t": dd.e_t, "seed_margin": rs.margin, "margin": r.margin,
                          "seed_rho": rs.worst_spectral_radius, "rho": r.worst_spectral_radius}
        rows.append((f"{label}: chirp E_T (%), NCF margin, worst set spectral radius; the seed's settings / default",
                     f"{e_seed:.2f}, {rs.margin:.3f}, {rs.worst_spectral_radius:.4f}",
                     f"{dd.e_t:.2f}, {r.margin:.3f}, {r.worst_spectral_radius:.4f}",
                     f"default: f_b {dd.settings.get('bandwidth_hz', float('nan')):.3g} Hz, filter "
                     f"{dd.settings.get('filter_cutoff_hz', float('nan')):.3g} Hz"
                     + (f", target pole {dd.settings['target_pole_hz']:.3g} Hz"
                        if "target_pole_hz" in dd.settings else "")))
    return rows, numbers


def _figure(table):
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.2))
    for kind, marker in (("physical", "o"), ("fitted", "s"), ("coupled", "^")):
        pts = [(r["default"]["plant_bw"], r["default"]["margin"], r["default"]["e_t"], r["seed"].get("margin", np.nan))
               for p, _, r in table if p.kind == kind and "failure" not in r["default"]]
        if not pts:
            continue
        bw, m, e, ms = map(np.array, zip(*pts))
        a1.semilogx(bw, m, marker, label=f"default, {kind}")
        a1.semilogx(bw, ms, marker, mfc="none", color="gray", label=f"seed's settings, {kind}")
        a2.semilogx(bw, e, marker, label=kind)
    a1.axhline(MIN_MARGIN, color="k", lw=0.8)
    a1.set(xlabel="plant bandwidth (Hz, -3 dB)", ylabel="NCF margin b(G, H Fs)", title="final-loop margin")
    a2.set(xlabel="plant bandwidth (Hz, -3 dB)", ylabel="chirp E_T (%)", title="default design: tracking")
    for a in (a1, a2):
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    return fig
