#!/usr/bin/python3
"""Charts of `rayprobe run --json` files and of the estimator study (Debian's python3-matplotlib).

    /usr/bin/python3 scripts/charts.py out/spd.json out/charts \
        [--study out/estimators.json] [--settings out/settings.json] [--scaling out/scaling.json]

From RUN.json (the main table run):
  yrun.png           YRUN per scene and RSA, log scale (hatched: flagged as too uncertain to rank)
  decomposition.png  TR split into intersection tests (YRAT*(TR-TAPP)), traversal
                     ((1-YRAT)*(TR-TAPP)) and application (TAPP), as shares of TR, per scene and RSA
  model.png          the performance model: each scene's TR - TAPP predicted from the other scenes
                     against the measured, log-log, one colour per RSA, the +-10% band drawn (only
                     when the file holds a "performance_model")
From --study (examples/estimator_study --json):
  estimators.png     overhead against |error| of TMIN_RSA, log-log, one point per estimator and regime
From --settings (one run of several settings of each RSA):
  pareto.png         TB against YRUN and against TR - TAPP per scene, each RSA setting a point, the
                     Pareto front (no other setting builds faster and traces faster) drawn
From --scaling (one run over SPD size factors):
  scaling.png        TB, TR - TAPP and memory (NG + NE, NER) against N, log-log, with the fitted slope
Figures without a value are left out and listed under the chart.
"""
import argparse
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402


def uncertain_handle():
    """The legend's one entry for hatching, drawn apart from the RSAs' colours."""
    return Patch(facecolor="white", edgecolor="black", hatch="//", label="hatched: too uncertain to rank")


def load(path):
    with open(path) as f:
        doc = json.load(f)
    rows = doc.get("rows")
    if not isinstance(rows, list):
        sys.exit(f"charts.py: {path}: no 'rows' array (is it the output of rayprobe run --json?)")
    return doc, rows


def short(rsa):
    return rsa.split(":")[0]


def undepthed(rsa):
    """The kd-tree's canonical name without the depth it derives from each scene's size."""
    return re.sub(r"(?<=[:,])depth=\d+,?", "", rsa).rstrip(",:")


def differing_settings(rsa, rsas):
    """The settings ("k=v") in which rsa differs from the other RSAs of its name among rsas."""
    def settings(r):
        return dict(kv.split("=", 1) for kv in r.partition(":")[2].split(",") if "=" in kv)
    mine = settings(rsa)
    others = [settings(r) for r in rsas if short(r) == short(rsa) and r != rsa]
    return [f"{k}={v}" for k, v in mine.items() if any(o.get(k) != v for o in others)]


def variant(rsa, rsas):
    """A label for rsa among rsas: its name alone, or with the settings in which it differs from
    the other RSAs of its name (kdtree:faces=0 beside kdtree:faces=1)."""
    differ = differing_settings(rsa, rsas)
    return short(rsa) + (":" + ",".join(differ) if differ else "")


def grouped(rows, by_family=False):
    """Scenes, RSAs and a (scene, RSA) -> row table. With by_family, an RSA is its name without
    settings when every scene has one row per name, else its name without the kd-tree's depth
    (derived from each scene); variant() names them on a chart."""
    def key(r):
        return r["rsa"]

    if by_family:
        seen = set()
        unique = True
        for r in rows:
            k = (r["scene"], short(r["rsa"]))
            unique = unique and k not in seen
            seen.add(k)
        if unique:
            def key(r):  # noqa: F811
                return short(r["rsa"])
        else:
            def key(r):  # noqa: F811
                return undepthed(r["rsa"])
    scenes, rsas = [], []
    for r in rows:
        if r["scene"] not in scenes:
            scenes.append(r["scene"])
        if key(r) not in rsas:
            rsas.append(key(r))
    table = {(r["scene"], key(r)): r for r in rows}
    return scenes, rsas, table


def number(r, key):
    """The figure's value, or None when it has none (undefined, not observable, not finite)."""
    v = r.get(key) if r else None
    if isinstance(v, (int, float)) and math.isfinite(v):
        return float(v)
    return None


def note_missing(fig, missing, y=0.005):
    if missing:
        text = "no value: " + ", ".join(missing)
        if len(text) > 220:
            text = text[:217] + "..."
        fig.text(0.01, y, text, fontsize=7)


def yrun_chart(rows, out):
    scenes, rsas, table = grouped(rows, by_family=True)
    fig, ax = plt.subplots(figsize=(max(6, 1.1 * len(scenes) * max(1, len(rsas)) / 2), 4))
    width = 0.8 / max(1, len(rsas))
    missing, handles = [], []
    for k, rsa in enumerate(rsas):
        xs, ys, hatch = [], [], []
        for i, s in enumerate(scenes):
            r = table.get((s, rsa))
            v = number(r, "YRUN")
            if v is None or v <= 0:
                missing.append(f"{s}/{variant(rsa, rsas)}")
                continue
            xs.append(i + (k - (len(rsas) - 1) / 2) * width)
            ys.append(v)
            hatch.append("//" if r.get("YRUN_flag") else "")
        bars = ax.bar(xs, ys, width, color=f"C{k}")
        for b, h in zip(bars, hatch):
            b.set_hatch(h)
        handles.append(Patch(facecolor=f"C{k}", label=variant(rsa, rsas)))
    ax.set_yscale("log")
    ax.set_xticks(range(len(scenes)))
    ax.set_xticklabels(scenes, rotation=30, ha="right")
    ax.set_ylabel("YRUN = (TR - TAPP) / TMIN_RSA")
    ax.set_title("Times slower than the ideal RSA")
    ax.legend(handles=handles + [uncertain_handle()], fontsize=8)
    note_missing(fig, missing)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "yrun.png"), dpi=110)
    plt.close(fig)


def decomposition_chart(rows, out):
    """TR = T_IT + traversal + TAPP, as shares of TR (T_IT = YRAT * (TR - TAPP))."""
    scenes, rsas, table = grouped(rows, by_family=True)
    fig, ax = plt.subplots(figsize=(max(7, 1.1 * len(scenes) * max(1, len(rsas)) / 2), 4.4))
    width = 0.8 / max(1, len(rsas))
    missing, handles = [], []
    for k, rsa in enumerate(rsas):
        xs, tests, trav, app, hatch = [], [], [], [], []
        for i, s in enumerate(scenes):
            r = table.get((s, rsa))
            tr, tapp, yrat = number(r, "TR"), number(r, "TAPP"), number(r, "YRAT")
            if tr is None or tapp is None or yrat is None or tr <= 0:
                missing.append(f"{s}/{variant(rsa, rsas)}")
                continue
            a = min(max(tapp / tr, 0.0), 1.0)
            f = min(max(yrat, 0.0), 1.0)
            xs.append(i + (k - (len(rsas) - 1) / 2) * width)
            tests.append((1 - a) * f)
            trav.append((1 - a) * (1 - f))
            app.append(a)
            hatch.append("//" if (r.get("YRAT_flag") or r.get("TAPP_flag")) else "")
        bottom2 = [t + v for t, v in zip(tests, trav)]
        parts = [("tests", tests, None, 1.0), ("traversal", trav, tests, 0.55),
                 ("application", app, bottom2, 0.2)]
        for name, heights, bottom, alpha in parts:
            group = ax.bar(xs, heights, width, bottom=bottom, color=f"C{k}", alpha=alpha)
            for b, h in zip(group, hatch):
                b.set_hatch(h)
            handles.append(Patch(facecolor=f"C{k}", alpha=alpha, label=f"{variant(rsa, rsas)}: {name}"))
    ax.set_ylim(0, 1.0)
    ax.set_xticks(range(len(scenes)))
    ax.set_xticklabels(scenes, rotation=30, ha="right")
    ax.set_ylabel("share of TR")
    ax.set_title("Where TR goes: intersection tests (YRAT*(TR-TAPP)), traversal, application (TAPP)\n"
                 "(hatched: YRAT or TAPP too uncertain to rank)", fontsize=10)
    ax.legend(handles=handles + [uncertain_handle()], fontsize=7, ncol=len(rsas) + 1, loc="upper center",
              bbox_to_anchor=(0.5, -0.28))
    note_missing(fig, missing)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "decomposition.png"), dpi=110)
    plt.close(fig)


MARKERS = "osD^v<>PX*h"


def estimators_chart(path, out):
    with open(path) as f:
        doc = json.load(f)
    regimes = doc.get("regimes")
    if not isinstance(regimes, list):
        sys.exit(f"charts.py: {path}: no 'regimes' array (is it the output of estimator_study --json?)")
    names = []
    for g in regimes:
        for e in g["estimators"]:
            if e["estimator"] not in names:
                names.append(e["estimator"])
    floor = 0.1  # percent: values at or below it are drawn on the floor (open markers)
    fig, ax = plt.subplots(figsize=(8.5, 6))
    missing = []
    for ri, g in enumerate(regimes):
        for e in g["estimators"]:
            ov, err = e.get("overhead_pct"), e.get("TMIN_RSA_error_pct")
            if ov is None or err is None:
                missing.append(f"{g['name']}/{e['estimator']}")
                continue
            x, y = (ov if ov > floor else floor), max(abs(err), floor)
            m = MARKERS[names.index(e["estimator"]) % len(MARKERS)]
            filled = ov > floor
            ax.scatter([x], [y], marker=m, s=55, color=f"C{ri}" if filled else "none",
                       edgecolors=f"C{ri}", linewidths=1.3)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("overhead [%]: extra CPU time of the estimate's runs over the bare replay\n"
                  "(open markers: 0.1% or less, i.e. within the noise of two runs, drawn at 0.1%)")
    ax.set_ylabel("|error| of TMIN_RSA against the truth [%]")
    ax.set_title(f"Estimators of TMIN_RSA: overhead against error ({doc.get('repeats', '?')} repeats, medians)")
    ax.grid(True, which="major", alpha=0.3)
    from matplotlib.lines import Line2D

    reg = [Line2D([], [], marker="o", ls="", color=f"C{i}", label=g["name"]) for i, g in enumerate(regimes)]
    est = [Line2D([], [], marker=MARKERS[i % len(MARKERS)], ls="", color="0.3", label=n) for i, n in enumerate(names)]
    l1 = ax.legend(handles=reg, title="regime", fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.add_artist(l1)
    ax.legend(handles=est, title="estimator", fontsize=8, loc="lower left", bbox_to_anchor=(1.01, 0.0))
    note_missing(fig, ["error undefined (truth 0): " + ", ".join(sorted({m.split('/')[0] for m in missing}))]
                 if missing else [])
    fig.tight_layout()
    fig.savefig(os.path.join(out, "estimators.png"), dpi=110)
    plt.close(fig)


def pareto(points):
    """The points no other point beats in both coordinates (smaller is better), sorted by x."""
    front = []
    for p in sorted(points):
        if not front or p[1] < front[-1][1]:
            front.append(p)
    return front


def pareto_chart(path, out):
    _, rows = load(path)
    scenes, rsas, table = grouped(rows)
    # each point labelled by the settings in which it differs from the others of its RSA
    labels = {rsa: differing_settings(rsa, rsas) for rsa in rsas}
    fams = []
    for r in rsas:
        if short(r) not in fams:
            fams.append(short(r))
    fig, axes = plt.subplots(2, len(scenes), figsize=(4.6 * len(scenes), 8), squeeze=False)
    missing = []
    for j, s in enumerate(scenes):
        for i, (key, ylabel) in enumerate((("YRUN", "YRUN"), ("SPEED", "TR - TAPP [s]"))):
            ax = axes[i][j]
            pts = []
            for rsa in rsas:
                r = table.get((s, rsa))
                tb = number(r, "TB")
                if key == "YRUN":
                    y = number(r, "YRUN")
                else:
                    tr, tapp = number(r, "TR"), number(r, "TAPP")
                    y = tr - tapp if tr is not None and tapp is not None else None
                if tb is None or y is None or tb <= 0 or y <= 0:
                    if i == 0 and r is not None:  # (a setting's name may differ between scenes)
                        missing.append(f"{s}/{rsa}")
                    continue
                k = fams.index(short(rsa))
                flagged = r.get("TB_flag") or (r.get("YRUN_flag") if key == "YRUN" else r.get("TR_flag"))
                ax.scatter([tb], [y], color=f"C{k}", marker=MARKERS[k], s=40,
                           facecolors="none" if flagged else f"C{k}")
                ax.annotate(",".join(labels[rsa]) or short(rsa), (tb, y), fontsize=6,
                            xytext=(3, 2), textcoords="offset points")
                pts.append((tb, y))
            front = pareto(pts)
            if len(front) > 1:
                ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=0.8, label="Pareto front")
            elif front:
                ax.scatter([front[0][0]], [front[0][1]], s=140, facecolors="none", edgecolors="k",
                           label="Pareto front")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("TB [s] (build)")
            ax.set_ylabel(ylabel)
            ax.set_title(f"{s}: TB against {ylabel.split(' [')[0]}", fontsize=10)
            ax.grid(True, which="both", alpha=0.2)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], marker=MARKERS[k], ls="", color=f"C{k}", label=f) for k, f in enumerate(fams)]
    handles.append(Line2D([], [], ls="--", color="k", label="Pareto front (lower left is better)"))
    handles.append(Line2D([], [], marker="o", ls="", markerfacecolor="none", color="0.3",
                          label="open: TB or the time figure flagged (too uncertain to rank)"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8)
    note_missing(fig, missing, y=0.04)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.savefig(os.path.join(out, "pareto.png"), dpi=110)
    plt.close(fig)


def fit_slope(xs, ys):
    """Least-squares slope of log y against log x (None with fewer than two points)."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y > 0]
    if len(pts) < 2:
        return None, None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    if sxx == 0:
        return None, None
    b = sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx
    return b, my - b * mx


def scaling_chart(path, out):
    _, rows = load(path)
    families = []
    for r in rows:
        fam = (re.sub(r":\d+$", "", r["scene"]), short(r["rsa"]))
        if fam not in families:
            families.append(fam)
    scene_names = []
    for f in families:
        if f[0] not in scene_names:
            scene_names.append(f[0])
    rsa_names = []
    for f in families:
        if f[1] not in rsa_names:
            rsa_names.append(f[1])

    def tr_minus_tapp(r):
        tr, tapp = number(r, "TR"), number(r, "TAPP")
        return tr - tapp if tr is not None and tapp is not None else None

    def nodes(r):
        ng, ne = number(r, "NG"), number(r, "NE")
        return ng + ne if ng is not None and ne is not None else None

    panels = [("TB [s]", lambda r: number(r, "TB")), ("TR - TAPP [s]", tr_minus_tapp),
              ("NG + NE (nodes)", nodes), ("NER (object references)", lambda r: number(r, "NER"))]
    fig, axes = plt.subplots(2, 2, figsize=(11, 9.5), squeeze=False)
    missing = set()
    for ax, (title, get) in zip([a for row in axes for a in row], panels):
        for fam in families:
            sub = [r for r in rows if re.sub(r":\d+$", "", r["scene"]) == fam[0] and short(r["rsa"]) == fam[1]]
            xs, ys = [], []
            for r in sorted(sub, key=lambda r: r["N"]):
                y = get(r)
                if y is None or y <= 0 or not r.get("N"):
                    missing.add(f"{r['scene']}/{fam[1]} {title.split(' ')[0]}")
                    continue
                xs.append(float(r["N"]))
                ys.append(y)
            if not xs:
                continue
            color = f"C{rsa_names.index(fam[1])}"
            marker = MARKERS[scene_names.index(fam[0]) % len(MARKERS)]
            b, a = fit_slope(xs, ys)
            label = f"{fam[0]}/{fam[1]}" + (f": slope {b:.2f}" if b is not None else "")
            ax.plot(xs, ys, marker=marker, ls="", color=color, label=label)
            if b is not None:
                ax.plot([xs[0], xs[-1]], [math.exp(a) * xs[0] ** b, math.exp(a) * xs[-1] ** b], color=color,
                        lw=0.8, ls="-" if scene_names.index(fam[0]) == 0 else "--")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("N (objects)")
        ax.set_ylabel(title)
        ax.set_title(f"{title.split(' [')[0]} against N (log-log)", fontsize=10)
        ax.grid(True, which="both", alpha=0.2)
        ax.legend(fontsize=7, title="scene/RSA: fitted slope", title_fontsize=7)
    note_missing(fig, sorted(missing))
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    fig.savefig(os.path.join(out, "scaling.png"), dpi=110)
    plt.close(fig)


def model_chart(doc, out):
    """Predicted (held out) against measured TR - TAPP, one point per scene and RSA."""
    models = [m for m in doc.get("performance_model", []) if m.get("scenes")]
    if not models:
        return False
    fig, ax = plt.subplots(figsize=(6, 5.4))
    lo, hi = math.inf, 0.0
    ringed = False
    for k, m in enumerate(models):
        xs = [p["measured"] for p in m["scenes"]]
        ys = [p["predicted"] for p in m["scenes"]]
        lo, hi = min(lo, *xs, *ys), max(hi, *xs, *ys)
        terms = " + ".join((["T_IT"] if m.get("measured_tests") else []) + m["terms"])
        label = f"{variant(undepthed(m['rsa']), [undepthed(x['rsa']) for x in models])}: {terms} (rms {100 * m['rms_error']:.1f}%, max {100 * m['max_abs_error']:.1f}%)"
        ax.scatter(xs, ys, color=f"C{k}", label=label, s=22)
        shaky = [p for p in m["scenes"] if p.get("tests_uncertain")]
        if shaky:  # a ring around the points whose T_IT is uncertain (YRAT flagged)
            ax.scatter([p["measured"] for p in shaky], [p["predicted"] for p in shaky], s=70,
                       facecolors="none", edgecolors=f"C{k}", linewidths=0.8,
                       label=None if ringed else "T_IT uncertain (YRAT flagged)")
            ringed = True
        worst = max(m["scenes"], key=lambda p: abs(p["error"]))
        ax.annotate(f"{worst['scene']} {100 * worst['error']:+.0f}%", (worst["measured"], worst["predicted"]),
                    fontsize=7, color=f"C{k}", xytext=(4, -10 - 9 * k), textcoords="offset points")
    lo, hi = lo / 1.5, hi * 1.5
    line = [lo, hi]
    ax.plot(line, line, color="black", linewidth=0.8)
    ax.fill_between(line, [v * 0.9 for v in line], [v * 1.1 for v in line], color="grey", alpha=0.2,
                    label="within 10%")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("TR - TAPP measured [s]")
    ax.set_ylabel("TR - TAPP predicted from the other scenes [s]")
    ax.set_title("Performance model: each scene held out of the fit")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "model.png"), dpi=110)
    plt.close(fig)
    return True


def main():
    ap = argparse.ArgumentParser(description="charts of rayprobe run --json files and the estimator study")
    ap.add_argument("run", help="rayprobe run --json file (the main table run)")
    ap.add_argument("out", help="directory for the PNGs")
    ap.add_argument("--study", help="estimator_study --json file")
    ap.add_argument("--settings", help="rayprobe run --json file over several settings of each RSA")
    ap.add_argument("--scaling", help="rayprobe run --json file over SPD size factors")
    a = ap.parse_args()
    doc, rows = load(a.run)
    os.makedirs(a.out, exist_ok=True)
    written = ["yrun.png", "decomposition.png"]
    yrun_chart(rows, a.out)
    decomposition_chart(rows, a.out)
    if model_chart(doc, a.out):
        written.append("model.png")
    if a.study:
        estimators_chart(a.study, a.out)
        written.append("estimators.png")
    if a.settings:
        pareto_chart(a.settings, a.out)
        written.append("pareto.png")
    if a.scaling:
        scaling_chart(a.scaling, a.out)
        written.append("scaling.png")
    print(f"charts.py: wrote {', '.join(written)} in {a.out}")


if __name__ == "__main__":
    main()
