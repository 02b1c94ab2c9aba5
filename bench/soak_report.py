#!/usr/bin/env python3
"""The soak bars of issue 14 from bench/soak.sh's output, and the RSS / ms-per-frame figure (gnuplot).

usage: bench/soak_report.py OUT CONFIG [CONFIG ...]   (CONFIG: a folder OUT/CONFIG holding one cforb_run output)

Per config it reads 00_resources.csv (every 100 frames: frame, VmRSS kB, ms_total, median ms_total since the
previous row), 00_frames.csv (ms_total of every frame) and summary.json (t_err, r_err with the official lengths),
prints a markdown table and writes OUT/soak.png.
"""
import csv
import json
import os
import statistics
import subprocess
import sys


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def bars(folder):
    resources = read_csv(os.path.join(folder, "00_resources.csv"))
    frames = read_csv(os.path.join(folder, "00_frames.csv"))
    summary = json.load(open(os.path.join(folder, "summary.json")))
    ms = [float(r["ms_total"]) for r in frames]
    rss = [(int(r["frame"]), int(r["rss_kb"])) for r in resources]
    after = [kb for frame, kb in rss if frame >= 199]  # the first sample at or after frame 200
    early = statistics.median(ms[200:700])
    late = statistics.median(ms[-500:])
    seq = summary["sequences"][0]
    return {
        "frames": len(frames),
        "lost": seq["lost_frames"],
        "rss_200_mb": after[0] / 1024.0,
        "rss_end_mb": after[-1] / 1024.0,
        "rss_max_mb": max(after) / 1024.0,
        "growth_end_mb": (after[-1] - after[0]) / 1024.0,
        "growth_max_mb": (max(after) - after[0]) / 1024.0,
        "ms_200_700": early,
        "ms_last_500": late,
        "ms_change_pct": 100.0 * (late - early) / early,
        "t_err": seq["eval"]["t_err_percent"] if seq["eval"] else float("nan"),
        "r_err": seq["eval"]["r_err_deg_per_m"] if seq["eval"] else float("nan"),
        "segments": seq["eval"]["segments"] if seq["eval"] else 0,
    }


def plot(out, configs):
    panels = []
    for name in configs:
        path = os.path.join(out, name, "00_resources.csv")
        panels.append((name, path))
    rss = ", ".join(f"'{p}' using 1:($2/1024) every ::1 with linespoints title '{n}'" for n, p in panels)
    ms = ", ".join(f"'{p}' using 1:4 every ::1 with linespoints title '{n}'" for n, p in panels)
    script = f"""set terminal pngcairo size 900,700
set output '{os.path.join(out, "soak.png")}'
set datafile separator ','
set multiplot layout 2,1 title 'Soak: synthetic street, cforb_run, samples every 100 frames'
set ylabel 'resident memory, MB'
set grid
plot {rss}
set xlabel 'frame'
set ylabel 'median ms/frame of the last 100'
plot {ms}
unset multiplot
"""
    subprocess.run(["gnuplot"], input=script, text=True, check=True)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out, configs = sys.argv[1], sys.argv[2:]
    print("| config | frames | lost | RSS at 200 MB | RSS end MB | growth 200→end MB | max growth MB | "
          "median ms 200–700 | median ms last 500 | change % | t_err % | r_err deg/m | segments |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in configs:
        b = bars(os.path.join(out, name))
        print(f"| {name} | {b['frames']} | {b['lost']} | {b['rss_200_mb']:.1f} | {b['rss_end_mb']:.1f} | "
              f"{b['growth_end_mb']:.2f} | {b['growth_max_mb']:.2f} | {b['ms_200_700']:.1f} | "
              f"{b['ms_last_500']:.1f} | {b['ms_change_pct']:+.1f} | {b['t_err']:.3f} | {b['r_err']:.5f} | "
              f"{b['segments']} |")
        ok_mem = b["growth_max_mb"] < 5.0
        ok_ms = abs(b["ms_change_pct"]) <= 10.0
        print(f"<!-- {name}: memory bar {'met' if ok_mem else 'MISSED'}, time bar {'met' if ok_ms else 'MISSED'} -->")
    plot(out, configs)


if __name__ == "__main__":
    main()
