#!/usr/bin/env python3
"""Plot and summarise the ChainMail benchmarks.

Reads the Google Benchmark JSON of chainmail_benchmarks (every repetition; medians are taken
here) and the memory probe's JSON written by benchmark.sh, writes the scaling plot (grid
elements vs ms per move, log-log, with the issue's targets) and prints a Markdown summary
with pass/fail against the targets.

  plot_scaling.py --benchmarks benchmarks.json [--memory memory.json]
                  [--plot Documentation/scaling.png] [--summary summary.md]
"""

import argparse
import json
import re
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

# The targets (Release, one thread).
WORST_TARGETS_MS = {50: 0.25, 256: 50.0}
LOCAL_SLOPE_NS = 10.0  # per moved element
LOCAL_INTERCEPT_US = 20.0  # per move
MEMORY_BYTES = 64.0  # per element, filter with input and output at 256^3
# For scale only (the figures, not measured here): a direct transcription of the
# paper's data structures.
TRANSCRIPTION_MS = {50: 9.0, 256: 2300.0}


def load_runs(path):
    """{(family, args): {counter: median}} over the repetitions, and the failed runs."""
    with open(path) as f:
        data = json.load(f)
    groups, failed = {}, []
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate":
            continue
        name = b.get("run_name", b["name"])
        if b.get("error_occurred"):
            failed.append(f"{name}: {b.get('error_message', 'error')}")
            continue
        family = name.split("/")[0]
        args = tuple((k, int(v)) for k, v in re.findall(r"/(\w+):(\d+)", name)
                     if k != "iterations")
        # CPU time per iteration, in the units of the counters.
        scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
        b["cpu_ms"] = b["cpu_time"] * scale
        b["cpu_us"] = b["cpu_ms"] * 1e3
        groups.setdefault((family, args), []).append(b)
    runs = {}
    for key, reps in groups.items():
        keys = {k for r in reps for k, v in r.items() if isinstance(v, (int, float))}
        med = {k: statistics.median(r[k] for r in reps if k in r) for k in keys}
        for k in ("ms_per_move", "us_per_move", "cpu_ms", "cpu_us"):
            if k in keys:
                med[k + "_min"] = min(r[k] for r in reps if k in r)
                med[k + "_max"] = max(r[k] for r in reps if k in r)
        med["repetitions"] = len(reps)
        runs[key] = med
    return data.get("context", {}), runs, failed


def select(runs, family, **fixed):
    out = []
    for (fam, args), r in runs.items():
        a = dict(args)
        if fam == family and all(a.get(k) == v for k, v in fixed.items()):
            out.append((a, r))
    return sorted(out, key=lambda ar: tuple(ar[0].values()))


def fit_line(xs, ys):
    """Least-squares y = a + b x."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else 0.0
    return my - b * mx, b


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def verdict(ok):
    return "**pass**" if ok else "**FAIL**"


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--benchmarks", required=True, help="chainmail_benchmarks JSON output")
    ap.add_argument("--memory", help="memory.json written by benchmark.sh")
    ap.add_argument("--plot", default="Documentation/scaling.png")
    ap.add_argument("--summary", help="also write the Markdown summary here")
    opts = ap.parse_args()

    context, runs, failed = load_runs(opts.benchmarks)
    worst = select(runs, "BM_LatticeWorstCase")
    local = select(runs, "BM_LatticeLocal")
    blocked = select(runs, "BM_LatticeBlocked")
    filt = select(runs, "BM_FilterMoveElement")

    lines = []
    add = lines.append
    load = context.get("load_avg")
    load = f"; load average at the start {', '.join(f'{x:.2f}' for x in load)}" if load else ""
    add(f"CPU: {cpu_model()}, {context.get('num_cpus', '?')} CPUs at "
        f"{context.get('mhz_per_cpu', '?')} MHz (one thread used); medians of "
        f"{max([r['repetitions'] for r in runs.values()] or [0])} repetitions{load}.")
    add("")
    add("Wall: steady-clock time of each Move() (what the targets mean). CPU: the process's CPU "
        "time per iteration (Google Benchmark's cpu_time; excludes time the thread was "
        "preempted by other load, includes the loop's two clock reads).")
    add("")
    add("| Figure | Wall (median) | CPU (median) | Target | Result (wall) | Result (CPU) |")
    add("|---|---|---|---|---|---|")
    by_n = {a["n"]: r for a, r in worst}
    for n, target in WORST_TARGETS_MS.items():
        if n in by_n:
            r = by_n[n]
            all_moved = r["min_moved"] == r["elements"]
            add(f"| Worst case {n}^3 (all {int(r['elements']):,} elements move), ms per move | "
                f"{r['ms_per_move']:.3g} ({r['ns_per_elem']:.2f} ns/element) | "
                f"{r['cpu_ms']:.3g} | <= {target:g} | "
                f"{verdict(r['ms_per_move'] <= target and all_moved)} | "
                f"{verdict(r['cpu_ms'] <= target and all_moved)} |")
    for n in sorted({a["n"] for a, _ in local}, reverse=True):
        cells = []
        for key in ("us_per_move", "cpu_us"):
            pts = [(r["moved"], r[key]) for a, r in local if a["n"] == n]
            if len(pts) < 2:
                break
            a0, b = fit_line([p[0] for p in pts], [p[1] for p in pts])
            within = all(us <= LOCAL_INTERCEPT_US + 1e-3 * LOCAL_SLOPE_NS * m for m, us in pts)
            ok = b * 1e3 <= LOCAL_SLOPE_NS and a0 <= LOCAL_INTERCEPT_US and within
            cells.append((f"{b * 1e3:.2f} ns/moved + {a0:.2f} us",
                          verdict(ok) if n == 256 else "(info) " + verdict(ok)))
        if len(cells) == 2:
            moved = [r["moved"] for a, r in local if a["n"] == n]
            add(f"| Local moves {n}^3, least-squares fit of time vs moved elements "
                f"({int(min(moved))}..{int(max(moved))} moved) | {cells[0][0]} | {cells[1][0]} | "
                f"<= {LOCAL_SLOPE_NS:g} ns/moved + {LOCAL_INTERCEPT_US:g} us | {cells[0][1]} | "
                f"{cells[1][1]} |")
    for a, r in local:
        if a["n"] == 256 and 100 <= r["moved"] <= 1000:
            limit = LOCAL_INTERCEPT_US + 1e-3 * LOCAL_SLOPE_NS * r["moved"]
            add(f"| Local move 256^3, +-{a['amp_pct'] / 100:g} spacing: {int(r['moved'])} moved, "
                f"us per move | {r['us_per_move']:.3g} ({r['ns_per_moved']:.2f} ns/moved) | "
                f"{r['cpu_us']:.3g} | <= {limit:.3g} | {verdict(r['us_per_move'] <= limit)} | "
                f"{verdict(r['cpu_us'] <= limit)} |")
    if opts.memory:
        with open(opts.memory) as f:
            mem = json.load(f)
        count = mem["n"] ** 3 - mem["baseline_n"] ** 3
        per = (mem["max_rss_kib"] - mem["baseline_max_rss_kib"]) * 1024.0 / count
        add(f"| Memory, filter + input + output at {mem['n']}^3, bytes per element "
            f"(max RSS {mem['max_rss_kib'] / 1024:.0f} MiB - {mem['baseline_max_rss_kib'] / 1024:.1f}"
            f" MiB at {mem['baseline_n']}^3, {mem['tool']}) | {per:.1f} | - | "
            f"<= {MEMORY_BYTES:g} | {verdict(per <= MEMORY_BYTES)} | - |")
    for a, r in filt:
        what = "MoveElement + Update" if a.get("update") else "MoveElement"
        add(f"| Filter {a['n']}^3 worst case, {what}, ms per move | {r['ms_per_move']:.3g} | "
            f"{r['cpu_ms']:.3g} | - | (info) | (info) |")
    for a, r in blocked:
        add(f"| Blocked move {a['n']}^3 (bottom pinned, bisection), ms per move | "
            f"{r['ms_per_move']:.3g} ({r['attempts']:.0f} attempts, fraction "
            f"{r['fraction']:.3f}, {int(r['moved'])} moved) | - (includes the untimed reset) | - "
            f"| (info) | - |")
    add("")
    add("| n | elements | wall ms per move (median) | min..max over repetitions |"
        " wall ns per element | CPU ms per move (median) | moved per move |")
    add("|---:|---:|---:|---:|---:|---:|---:|")
    for a, r in worst:
        add(f"| {a['n']} | {int(r['elements']):,} | {r['ms_per_move']:.4g} | "
            f"{r['ms_per_move_min']:.4g}..{r['ms_per_move_max']:.4g} | "
            f"{r['ns_per_elem']:.2f} | {r['cpu_ms']:.4g} | {int(r['moved']):,} |")
    if local:
        add("")
        add("| n | amplitude (spacing) | moved per move | wall us per move (median) |"
            " min..max | wall ns per moved element | CPU us per move (median) |")
        add("|---:|---:|---:|---:|---:|---:|---:|")
        for a, r in local:
            add(f"| {a['n']} | +-{a['amp_pct'] / 100:g} | {int(r['moved']):,} | "
                f"{r['us_per_move']:.3g} | {r['us_per_move_min']:.3g}..{r['us_per_move_max']:.3g} | "
                f"{r['ns_per_moved']:.2f} | {r['cpu_us']:.3g} |")
    if failed:
        add("")
        add("Failed runs:")
        for f in failed:
            add(f"- {f}")
    summary = "\n".join(lines)
    print(summary)
    if opts.summary:
        with open(opts.summary, "w") as f:
            f.write(summary + "\n")

    # The plot: worst-case scaling (left), local moves (right).
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 5))
    if worst:
        xs = [r["elements"] for _, r in worst]
        ys = [r["ms_per_move"] for _, r in worst]
        ax.loglog(xs, ys, "o-", color="C0", label="vtkChainMailLattice::Move, worst case (wall)")
        ax.loglog(xs, [r["cpu_ms"] for _, r in worst], ".:", color="C0", alpha=0.6,
                  label="the same, CPU time")
        for (a, r), x, y in zip(worst, xs, ys):
            ax.annotate(f"{a['n']}$^3$", (x, y), textcoords="offset points", xytext=(-8, 8),
                        fontsize=8)
    for a, r in filt:
        if not a.get("update"):
            ax.loglog([r["elements"]], [r["ms_per_move"]], "s", color="C2",
                      label=f"vtkChainMailFilter::MoveElement, {a['n']}$^3$")
    tx = [n ** 3 for n in WORST_TARGETS_MS]
    ax.loglog(tx, list(WORST_TARGETS_MS.values()), "v", color="red", markersize=10, ls="none",
              label="target (at most)")
    for n, t in WORST_TARGETS_MS.items():
        ax.annotate(f"{t:g} ms", (n ** 3, t), textcoords="offset points", xytext=(8, -12),
                    color="red", fontsize=8)
    ax.loglog([n ** 3 for n in TRANSCRIPTION_MS], list(TRANSCRIPTION_MS.values()), "x--",
              color="gray", label="paper-style transcription (issue's figure)")
    ax.set_xlabel("grid elements")
    ax.set_ylabel("ms per move")
    ax.set_title("Every element moves")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)

    for i, n in enumerate(sorted({a["n"] for a, _ in local}, reverse=True)):
        pts = sorted((r["moved"], r["us_per_move"]) for a, r in local if a["n"] == n)
        bx.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", color=f"C{i}",
                  label=f"local moves, {n}$^3$")
    if local:
        ms = [r["moved"] for _, r in local]
        grid = [min(ms) * (max(ms) / min(ms)) ** (t / 50) for t in range(51)]
        bx.loglog(grid, [LOCAL_INTERCEPT_US + 1e-3 * LOCAL_SLOPE_NS * m for m in grid], "--",
                  color="red", label="target: 20 us + 10 ns per moved element")
    bx.set_xlabel("elements moved per move")
    bx.set_ylabel("us per move")
    bx.set_title("Local moves (grab the centre, +-amplitude along x)")
    bx.grid(True, which="both", alpha=0.3)
    bx.legend(fontsize=8)
    fig.suptitle("3D ChainMail, float lattice, one thread")
    fig.tight_layout()
    fig.savefig(opts.plot, dpi=110)
    print(f"\nwrote {opts.plot}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
