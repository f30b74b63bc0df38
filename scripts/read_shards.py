#!/usr/bin/python3
"""Reads a `skytopia collect` folder with the Python standard library and numpy (docs/data.md).

    python3 scripts/read_shards.py data/train        # one line per flight, then the totals

Import it to iterate flights in your own loader: `for meta, steps, frames, goals in flights(shard)`.
"""
import io
import json
import sys
import tarfile
from pathlib import Path

import numpy as np


def flights(shard_path):
    """Yields (meta, steps [T,30] float32, frames [T,S,S,3] uint8, goals [G,S,S,3] uint8)."""
    with tarfile.open(shard_path) as tar:
        members = {m.name: m for m in tar.getmembers()}

        def load(name):
            return np.load(io.BytesIO(tar.extractfile(members[name]).read()))

        for name in sorted(members):
            if name.endswith(".json"):
                key = name[: -len(".json")]
                meta = json.loads(tar.extractfile(members[name]).read())
                yield meta, load(key + ".steps.npy"), load(key + ".frames.npy"), load(key + ".goals.npy")


def main(folder):
    manifest = json.loads((Path(folder) / "manifest.json").read_text())
    columns = manifest["columns"]
    label = slice(columns.index("a_vx"), columns.index("a_yaw_rate") + 1)
    rows = 0
    for shard in sorted((Path(folder) / "shards").glob("*.tar")):
        for meta, steps, frames, goals in flights(shard):
            assert steps.shape == (meta["steps"], len(columns)) and frames.shape[0] == meta["steps"]
            print(f"{meta['key']} {meta['termination']} steps {steps.shape[0]} frames "
                  f"{'x'.join(map(str, frames.shape))} goals {goals.shape[0]} "
                  f"mean label {[round(float(v), 3) for v in steps[:, label].mean(axis=0)]}")
            rows += steps.shape[0]
    print(f"{len(manifest['flights'])} flights, {rows} steps")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
