#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz/corpus/<target>/ from small real files: the first
vertices of the real 3DGS captures in tests/data, a procedural scene's scene.json and collision
mesh, benchmark episodes, the protocol's messages, the hostile suite's request targets and the bundled
checkpoints' meta. Run it
from the repository root after `skytopia scene generate indoor-01` (the scene comes from
$SKYTOPIA_CACHE_DIR, ~/.cache/skytopia by default); inputs a fuzzer found go in the same
folders by hand, named crash-<what>.
Usage: python3 tests/fuzz/make_corpus.py [--demo DEMO_SHARD.tar]"""
import json
import os
import struct
import sys

OUT = "tests/fuzz/corpus"
CACHE = os.environ.get("SKYTOPIA_CACHE_DIR", os.path.expanduser("~/.cache/skytopia"))


def put(target, name, data):
    os.makedirs(f"{OUT}/{target}", exist_ok=True)
    with open(f"{OUT}/{target}/{name}", "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def ply_prefix(path, vertices):
    """The header of a binary PLY with its vertex count cut to `vertices`, and their records."""
    raw = open(path, "rb").read()
    end = raw.index(b"end_header\n") + len(b"end_header\n")
    header = raw[:end].decode()
    props = [l for l in header.splitlines() if l.startswith("property float")]
    count = int(header.split("element vertex ")[1].split()[0])
    header = header.replace(f"element vertex {count}", f"element vertex {vertices}")
    return header.encode() + raw[end:end + vertices * 4 * len(props)]


def gaussians():
    put("gaussian_ply", "inria-sh3-4.ply", ply_prefix("tests/data/inria-sh3-3027.ply", 4))
    ascii_ply = ("ply\nformat ascii 1.0\nelement vertex 2\n" +
                 "".join(f"property float {p}\n" for p in
                         ["x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0",
                          "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"]) +
                 "end_header\n0 0 0 0.5 0.5 0.5 1 -3 -3 -3 1 0 0 0\n1 2 3 0 0 0 -1 -2 -2 -2 0 1 0 0\n")
    put("gaussian_ply", "ascii-sh0-2.ply", ascii_ply)
    put("splat", "antimatter-8.splat", open("tests/data/antimatter-5691.splat", "rb").read()[:8 * 32])
    put("splat", "empty.splat", b"")


def meshes():
    raw = open(f"{CACHE}/indoor-01/collision.ply", "rb").read()
    end = raw.index(b"end_header\n") + len(b"end_header\n")
    header = raw[:end].decode()
    nv = int(header.split("element vertex ")[1].split()[0])
    # 8 vertices and the first faces whose indices stay below 8.
    verts = raw[end:end + nv * 12]
    faces, off = [], end + nv * 12
    while off < len(raw) and len(faces) < 4:
        n = raw[off]
        idx = struct.unpack_from(f"<{n}i", raw, off + 1)
        off += 1 + 4 * n
        if max(idx) < 8:
            faces.append(bytes([n]) + struct.pack(f"<{n}i", *idx))
    small = (header.replace(f"element vertex {nv}", "element vertex 8")
             .replace(header.split("element face ")[1].split()[0], str(len(faces)), 1))
    put("mesh_ply", "indoor-01-8.ply", small.encode() + verts[:8 * 12] + b"".join(faces))
    put("mesh_ply", "ascii-tri.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    cube = "".join(f"v {x} {y} {z}\n" for x in (0, 1) for y in (0, 1) for z in (0, 1))
    cube += "f 1 2 4 3\nf 5 6 8 7\nf 1 2 6 5\nf -1 -2 -3\nf 2/1/1 4//2 3\n# comment\n"
    put("mesh_obj", "cube.obj", cube)


def scenes_and_episodes():
    put("scene_json", "indoor-01.json", open(f"{CACHE}/indoor-01/scene.json").read())
    bench = json.load(open("assets/benchmark/ood.json"))
    two = dict(bench, episodes=bench["episodes"][:2])
    put("episodes", "ood-2.json", json.dumps(two, indent=1))
    put("episodes", "one-episode.json", json.dumps(bench["episodes"][0]))


def messages():
    fly = {"op": "fly", "scene": "indoor-01", "agent": "expert", "mode": "point",
           "goal": [3, 1, 1], "goal_yaw": 0.5, "start": [7.3, 5.6, 1], "start_yaw": 0,
           "seed": 3, "speed": 2}
    for name, m in {"hello": {"op": "hello", "token": "t"}, "ping": {"op": "ping"}, "fly": fly,
                    "compare": dict(fly, op="compare", agents=["expert", "goal-follower"]),
                    "compare-from": {"op": "compare", "from": 4, "agents": ["expert", "bc"]},
                    "stop": {"op": "stop", "flight": "f1"},
                    "speed": {"op": "speed", "flight": "f1", "speed": 4},
                    "take-control": {"op": "take_control"}}.items():
        put("ws_request", f"{name}.json", json.dumps(m))
    for name, m in {"subscribe": {"op": "subscribe", "subscriptions": [{"id": 0, "channelId": 1},
                                                                       {"id": 1, "channelId": 8}]},
                    "unsubscribe": {"op": "unsubscribe", "subscriptionIds": [0, 7]},
                    "unknown-channel": {"op": "subscribe",
                                        "subscriptions": [{"id": 2, "channelId": 4242}]},
                    "advertise": {"op": "advertise", "channels": [{"id": 1, "topic": "/cmd"}]}
                    }.items():
        put("foxglove_ws", f"{name}.json", json.dumps(m))
    put("foxglove_ws", "malformed.json", '{"op":"subscribe","subscriptions":[')
    for i, t in enumerate(["/", "/assets/app.js?v=2", "/%2e%2e/%2e%2e/etc/passwd",
                           "/assets/../../secret", "/api/scenes/indoor-01/view?x=1&y=2&yaw=0.5",
                           "/api/episodes?scene=indoor-01&agent=expert", "/index.html%00.js",
                           "/%252e%252e/x", "/..%5c..%5csecret"]):
        put("http_target", f"target-{i}.txt", t)
    doubles = struct.pack("<26d", 1, 2, 1.5, 0, 0, 0, 1, 0.5, 0, 0, 0, 0, 0.1,
                          0.8, -0.2, 0, 0, 0, 0.3, 3, 1, 1, 0, 0, 0.38, 0.92)
    put("dds_messages", "odometry-twist-goal.bin", doubles + b"drone1")
    put("dds_messages", "nan.bin", struct.pack("<26d", *([float("nan")] * 26)) + b"dds:drone_2")


def checkpoints():
    """The meta JSON of the bundled checkpoints (a string in each libtorch archive's pickle),
    and the sidecar of one."""
    import zipfile
    for name in ["skytopia", "bc"]:
        with zipfile.ZipFile(f"assets/policy/{name}.pt") as z:
            pickle = z.read(next(n for n in z.namelist() if n.endswith("/data.pkl")))
        start = pickle.index(b'{"config"')
        meta, _ = json.JSONDecoder().raw_decode(pickle[start:].decode("utf-8", "ignore"))
        put("checkpoint_meta", f"{name}-meta.json", json.dumps(meta))
    put("checkpoint_meta", "sidecar.json",
        json.dumps({"name": "bc", "description": "a baseline", "commit": "abc1234"}))


def demonstrations(shard):
    put("demonstrations", "one-flight.tar", open(shard, "rb").read())


if __name__ == "__main__":
    gaussians()
    meshes()
    scenes_and_episodes()
    messages()
    checkpoints()
    if "--demo" in sys.argv:
        demonstrations(sys.argv[sys.argv.index("--demo") + 1])
