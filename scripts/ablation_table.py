#!/usr/bin/env python3
"""Prints the ablation table (paper Table 2) from several `skytopia eval --out` folders.

Usage: scripts/ablation_table.py LABEL=EVAL_DIR[:RUN_DIR] ...

Each EVAL_DIR holds the table.json that `skytopia eval` writes. RUN_DIR, when given, is the
training run whose loss.csv gives the last validation act loss.
"""
import csv
import json
import sys
from pathlib import Path


def last_val_act(run_dir: Path) -> str:
    rows = [r for r in csv.DictReader(open(run_dir / "loss.csv")) if r["kind"] == "val"]
    return f"{float(rows[-1]['act']):.3f}" if rows else "—"


def pct(mean, std):
    return f"{mean:.1f} ± {std:.1f} %" if std else f"{mean:.1f} %"


def main(args):
    if not args or any("=" not in a for a in args):
        sys.exit(__doc__)
    print("| run | point SR ↑ | point SPL ↑ | point NE (m) ↓ | point OS ↑ | point CR ↓ |"
          " image / free SR | validation act |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for arg in args:
        label, dirs = arg.split("=", 1)
        eval_dir, _, run_dir = dirs.partition(":")
        table = Path(eval_dir) / "table.json"
        if not table.is_file():
            sys.exit(f"{table}: not found (run skytopia eval --out {eval_dir} first)")
        rows = {r["mode"]: r for r in json.load(open(table))["rows"]}
        if "point" not in rows:
            sys.exit(f"{table}: no point-goal row")
        m, s = rows["point"]["mean"], rows["point"]["std"]
        other = " / ".join(f"{rows[k]['mean']['sr']:.1f} %" if k in rows else "—"
                           for k in ("image", "free"))
        val = last_val_act(Path(run_dir)) if run_dir else "—"
        print(f"| {label} | {pct(m['sr'], s['sr'])} | {m['spl']:.2f} | {m['ne']:.2f} ± {s['ne']:.2f}"
              f" | {m['os']:.0f} % | {m['cr']:.0f} % | {other} | {val} |")


if __name__ == "__main__":
    main(sys.argv[1:])
