#!/usr/bin/env python3
"""The soak bars of issue 14 from bench/soak.sh's output, and the RSS / ms-per-frame figure (gnuplot).

usage: bench/soak_report.py OUT CONFIG [CONFIG ...]   (CONFIG: a folder OUT/CONFIG holding one cforb_run output)

Per config it reads 00_resources.csv (every 100 frames: frame, VmRSS kB, ms_total, median ms_total since the
previous row, process CPU seconds so far), 00_frames.csv (ms_total of every frame) and summary.json (t_err, r_err with the official lengths),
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
    # Mean CPU ms per frame between samples: the wall ms above follow the machine's load, CPU time does not.
    cpu = [(int(r["frame"]), float(r["cpu_s"])) for r in resources] if "cpu_s" in resources[0] else []

    def cpu_ms(first, last):  # over the samples at or after `first` up to the one at or after `last`
        a = next(p for p in cpu if p[0] >= first)
        b = next(p for p in cpu if p[0] >= last)
        return 1000.0 * (b[1] - a[1]) / (b[0] - a[0])

    n = len(frames)
    cpu_early = cpu_ms(199, 699) if cpu else float("nan")
    cpu_late = cpu_ms(n - 501, n - 1) if cpu else float("nan")
    return {
        "cpu_200_700": cpu_early,
        "cpu_last_500": cpu_late,
        "cpu_change_pct": 100.0 * (cpu_late - cpu_early) / cpu_early if cpu else float("nan"),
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
    series = []
    for name in configs:
        resources = read_csv(os.path.join(out, name, "00_resources.csv"))
        data = os.path.join(out, name + "_soak.dat")  # frame, RSS MB, median wall ms, CPU ms/frame since last row
        with open(data, "w") as f:
            prev = None
            for r in resources:
                frame, cpu = int(r["frame"]), float(r.get("cpu_s", "nan"))
                if prev and frame == prev[0]:
                    continue
                cpu_ms = 1000.0 * (cpu - prev[1]) / (frame - prev[0]) if prev else float("nan")
                f.write(f"{frame} {int(r['rss_kb']) / 1024.0:.3f} {float(r['median_ms_total']):.3f} {cpu_ms:.3f}\n")
                prev = (frame, cpu)
        series.append((name, data))

    def lines(column):
        return ", ".join(f"'{d}' using 1:{column} with linespoints title '{n}'" for n, d in series)

    script = f"""set terminal pngcairo size 900,900 noenhanced
set output '{os.path.join(out, "soak.png")}'
set multiplot layout 3,1 title 'Soak: synthetic street through cforb_run, a sample every 100 frames'
set grid
set ylabel 'resident memory, MB'
plot {lines(2)}
set ylabel 'median wall ms/frame'
plot {lines(3)}
set xlabel 'frame'
set ylabel 'CPU ms/frame'
plot {lines(4)}
unset multiplot
"""
    subprocess.run(["gnuplot"], input=script, text=True, check=True)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out, configs = sys.argv[1], sys.argv[2:]
    print("| config | frames | lost | RSS at 200 MB | RSS end MB | growth 200→end MB | max growth MB | "
          "median ms 200–700 | median ms last 500 | change % | CPU ms/frame 200–700 | CPU ms/frame last 500 | "
          "change % | t_err % | r_err deg/m | segments |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in configs:
        b = bars(os.path.join(out, name))
        print(f"| {name} | {b['frames']} | {b['lost']} | {b['rss_200_mb']:.1f} | {b['rss_end_mb']:.1f} | "
              f"{b['growth_end_mb']:.2f} | {b['growth_max_mb']:.2f} | {b['ms_200_700']:.1f} | "
              f"{b['ms_last_500']:.1f} | {b['ms_change_pct']:+.1f} | {b['cpu_200_700']:.1f} | {b['cpu_last_500']:.1f} | "
              f"{b['cpu_change_pct']:+.1f} | {b['t_err']:.3f} | {b['r_err']:.5f} | "
              f"{b['segments']} |")
        ok_mem = b["growth_max_mb"] < 5.0
        ok_ms = abs(b["ms_change_pct"]) <= 10.0
        ok_cpu = abs(b["cpu_change_pct"]) <= 10.0
        print(f"<!-- {name}: memory bar {'met' if ok_mem else 'MISSED'}, wall-time bar {'met' if ok_ms else 'MISSED'}, "
              f"CPU-time bar {'met' if ok_cpu else 'MISSED'} -->")
    plot(out, configs)


if __name__ == "__main__":
    main()
