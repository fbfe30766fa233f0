#!/usr/bin/env python3
"""Plots a fitted diffusion profile against its reference (called by `dms_fit fit --plot`).

usage: plot_profile.py PLOTDATA.json OUT.png

PLOTDATA.json is written by dms_fit (PlotData in apps/fit/profile_fit_job.cpp):
  {"title", "length_unit", "channels": [{"name", "range": [lo, hi], "max_rel_error",
   "energy_rel_error", "r": [...], "reference": [r R_ref(r)], "fit": [r R_fit(r)]}]}
Top: log-log r R_d(r) per channel, reference solid, fit dashed, the fitted radius range shaded.
Bottom: the relative error of r R_d(r) (fit / reference - 1).
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLORS = {"R": "tab:red", "G": "tab:green", "B": "tab:blue"}


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 1
    with open(argv[1]) as f:
        data = json.load(f)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 7), sharex=True,
                                      gridspec_kw={"height_ratios": [2, 1]})
    for ch in data["channels"]:
        name, color = ch["name"], COLORS.get(ch["name"], "k")
        if not ch.get("r"):
            continue  # a zero channel (alpha' = 0)
        r, ref, fit = ch["r"], ch["reference"], ch["fit"]
        top.loglog(r, ref, color=color, lw=1.5, label=f"{name} better dipole")
        top.loglog(r, fit, color=color, lw=1.2, ls="--",
                   label=f"{name} fit (max err {100 * ch['max_rel_error']:.2g}%)")
        err = [(b / a - 1) if a > 0 else 0 for a, b in zip(ref, fit)]
        bottom.semilogx(r, err, color=color, lw=1.2)
        lo, hi = ch["range"]
        top.axvspan(lo, hi, color=color, alpha=0.04)
        bottom.axvspan(lo, hi, color=color, alpha=0.04)
    unit = data.get("length_unit", "scene")
    top.set_ylabel(f"r R_d(r)  [1/{unit}]")
    top.set_title(data.get("title", ""), fontsize=10)
    top.legend(fontsize=7)
    top.grid(True, which="both", alpha=0.3)
    bottom.set_xlabel(f"r  [{unit}]")
    bottom.set_ylabel("fit / reference - 1")
    bottom.axhline(0, color="k", lw=0.5)
    bottom.grid(True, which="both", alpha=0.3)
    # y range of the error panel: the errors inside the fitted ranges (outside, a fit may fall
    # to 0, i.e. -100%, which would hide the in-range error).
    lims = [b / a - 1 for ch in data["channels"] if ch.get("r")
            for x, a, b in zip(ch["r"], ch["reference"], ch["fit"])
            if a > 0 and ch["range"][0] <= x <= ch["range"][1]]
    if lims:
        m = max(min(max(abs(x) for x in lims), 2.0), 1e-6)
        bottom.set_ylim(-1.5 * m, 1.5 * m)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
