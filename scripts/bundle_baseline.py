#!/usr/bin/env python3
"""Bundles a baseline trained by `scripts/experiments.sh baselines` as an agent.

Usage: scripts/bundle_baseline.py NAME --commit REV [--steps 1000] [--seeds 0,1,2] [--threads 1]
                                  [--note TEXT]

Reads runs/baselines/NAME (config.json, loss.csv, deployed.pt) and its evaluation
runs/baselines/eval_NAME_sSTEPS/table.json, then writes assets/policy/NAME.pt and the sidecar
assets/policy/NAME.json: the commands, data, commit and metrics that produced it. REV is the
commit of the binary that trained it. A checkpoint over 20 MB is refused (docs/baselines.md gives
the command that makes it instead).
"""
import argparse
import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

LIMIT_MB = 20
ROOT = Path(__file__).resolve().parent.parent


def fail(message):
    sys.exit(f"{Path(sys.argv[0]).name}: {message}")


def read_json(path: Path):
    if not path.is_file():
        fail(f"{path}: not found")
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as e:
        fail(f"{path}: not JSON ({e})")


def losses(run: Path):
    """The validation rows of loss.csv, and the seconds of its last row."""
    path = run / "loss.csv"
    if not path.is_file():
        fail(f"{path}: not found")
    rows = list(csv.DictReader(path.open()))
    if not rows:
        fail(f"{path}: no rows")
    skip = {"kind", "step", "lr", "grad_norm", "seconds"}
    val = [{"step": int(r["step"]), **{k: float(v) for k, v in r.items() if k not in skip}}
           for r in rows if r["kind"] == "val"]
    return val, float(rows[-1]["seconds"]), int(rows[-1]["step"])


def check_commit(rev: str):
    known = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--verify", "-q",
                            rev + "^{commit}"], stdout=subprocess.DEVNULL)
    if known.returncode != 0:
        fail(f"--commit {rev}: not a commit of this repository")


def deployed_mb(deployed: Path) -> float:
    """The size of a finished run's deployed checkpoint, refused over the assets/ limit."""
    if not deployed.is_file():
        fail(f"{deployed}: not found (the run has not finished)")
    size_mb = deployed.stat().st_size / 2**20
    if size_mb > LIMIT_MB:
        fail(f"{deployed}: {size_mb:.1f} MB, over the {LIMIT_MB} MB limit for assets/")
    return size_mb


def flights(data: Path) -> int:
    return sum(1 for _ in data.glob("*/*/flight.json"))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("name")
    p.add_argument("--commit", required=True, help="the commit of the binary that trained it")
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument("--seeds", default="0,1,2", help="the seeds its evaluation flew")
    p.add_argument("--threads", type=int, default=1, choices=(1, 2),
                   help="torch threads of the training run (1: two runs side by side)")
    p.add_argument("--note", default="", help="a note on the run or its evaluation, kept in the sidecar")
    a = p.parse_args()

    check_commit(a.commit)
    run = ROOT / "runs" / "baselines" / a.name
    evaluation = ROOT / "runs" / "baselines" / f"eval_{a.name}_s{a.steps}"
    config = read_json(run / "config.json")
    table = read_json(evaluation / "table.json")
    deployed = run / "deployed.pt"
    size_mb = deployed_mb(deployed)
    val, seconds, last_step = losses(run)
    if last_step != a.steps:
        fail(f"{run}/loss.csv ends at step {last_step}, not {a.steps}")
    method = config["method"]
    count = flights(ROOT / "data" / "train")
    rows = {r["mode"]: r for r in table.get("rows", [])}
    if not rows:
        fail(f"{evaluation}/table.json: no rows")
    first = next(iter(rows.values()))
    sidecar = {
        "name": a.name,
        "description": config.get("description", ""),
        "file": f"assets/policy/{a.name}.pt",
        "kind": f"baseline, deployed checkpoint (method {method}, {size_mb:.1f} MB)",
        "commands": [
            "bash scripts/experiments.sh data ood   # the expert flights and the OOD episodes",
            f"skytopia train --config policy/configs/{a.name}.json --data data/train"
            f" --out runs/baselines/{a.name} --steps {a.steps} --threads {a.threads}",
            f"skytopia eval --agent {method} --checkpoint runs/baselines/{a.name}/deployed.pt"
            " --episodes runs/ood/*.json --modes point,image,free --threads 1"
            f" --seeds {a.seeds}"
            f" --out runs/baselines/eval_{a.name}_s{a.steps}",
            f"cp runs/baselines/{a.name}/deployed.pt assets/policy/{a.name}.pt",
        ],
        "data": {
            "flights": count,
            "held_out": "every tenth flight, for the validation loss",
            "rate_hz": 50,
            "image_size": config["model"]["image_size"],
            "scenes": "the 89 train scenes (2 flights per indoor and urban scene, 1 per"
                      " vegetation scene); no OOD scene",
        },
        "commit": a.commit,
        "training": {
            "steps": a.steps,
            "batch": config["train"]["batch"],
            "seconds": round(seconds),
            "note": "one torch thread, with a second run on the other core" if a.threads == 1
                    else "two torch threads, the run alone on the 2 cores",
        },
        "metrics": {
            "validation_losses": val,
            "ood_eval": {
                "episodes": first["episodes"] // first["seeds"],  # runs per mode / seeds
                "seeds": first["seeds"],
                "modes": {mode: {"mean": r["mean"], "std_over_seeds": r["std"]}
                          for mode, r in rows.items()},
            },
        },
    }
    if a.note:
        sidecar["note"] = a.note
    assets = ROOT / "assets" / "policy"
    shutil.copyfile(deployed, assets / f"{a.name}.pt")
    (assets / f"{a.name}.json").write_text(json.dumps(sidecar, indent=2) + "\n")
    print(f"assets/policy/{a.name}.pt ({size_mb:.1f} MB) and {a.name}.json written")


if __name__ == "__main__":
    main()
