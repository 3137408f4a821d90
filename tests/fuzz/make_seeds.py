#!/usr/bin/env python3
"""Writes the small hand-made seed inputs of the fuzz targets into tests/fuzz/corpus/<target>/.
Each seed reaches a different part of its reader (see the comment above it); the examples/
files and, where present, ../shared/bodies are added by scripts/fuzz.sh at run time.
Deterministic; rerun after changing it.  Usage: python3 tests/fuzz/make_seeds.py
"""
import base64
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def write(target, name, data):
    folder = os.path.join(HERE, "corpus", target)
    os.makedirs(folder, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(os.path.join(folder, name), mode) as f:
        f.write(data)


# --- glTF: one buffer holding a unit quad (4 float positions, 6 ushort indices), 4 JOINTS_0
# (ubyte), 4 WEIGHTS_0 (float), 2 inverse bind matrices.
positions = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0)
indices = struct.pack("<6H", 0, 1, 2, 0, 2, 3) + b"\0\0"
joints = struct.pack("<16B", *([0, 1, 0, 0] * 4))
weights = struct.pack("<16f", *([0.5, 0.5, 0, 0] * 4))
identity = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
ibm = struct.pack("<32f", *(identity * 2))
blob = positions + indices + joints + weights + ibm
views = []
offset = 0
for part in (positions, indices, joints, weights, ibm):
    views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(part)})
    offset += len(part)
views[1]["byteLength"] = 12


def quad_gltf(uri=None, skin=False, mode=None):
    primitive = {"attributes": {"POSITION": 0}, "indices": 1}
    if mode is not None:
        primitive["mode"] = mode
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "translation": [0, 1, 0], "rotation": [0, 0, 0, 1],
                   "scale": [1, 1, -1], "children": [1]},
                  {"name": "child", "matrix": identity, "children": [2]},
                  {"name": "leaf"}],
        "meshes": [{"name": "quad", "primitives": [primitive]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
        "bufferViews": [dict(v) for v in views[:2]],
        "buffers": [{"byteLength": len(blob)}],
    }
    if uri is not None:
        doc["buffers"][0]["uri"] = uri
    if skin:
        primitive["attributes"]["JOINTS_0"] = 2
        primitive["attributes"]["WEIGHTS_0"] = 3
        doc["accessors"] += [
            {"bufferView": 2, "componentType": 5121, "count": 4, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC4"},
            {"bufferView": 4, "componentType": 5126, "count": 2, "type": "MAT4"},
        ]
        doc["bufferViews"] = [dict(v) for v in views]
        doc["skins"] = [{"joints": [1, 2], "inverseBindMatrices": 4}]
        doc["nodes"][0]["skin"] = 0
    return doc


def glb(doc, binary):
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text
    body += struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


data_uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
# Text glTF, buffer as a data URI, node hierarchy with TRS, matrix and a mirroring scale.
write("gltf", "quad.gltf", json.dumps(quad_gltf(data_uri), indent=1))
# Binary glTF, skinned (JOINTS_0, WEIGHTS_0, inverse bind matrices).
write("gltf", "skinned.glb", glb(quad_gltf(skin=True), blob))
# Triangle strip and fan.
write("gltf", "strip.glb", glb(quad_gltf(mode=5), blob))
write("gltf", "fan.gltf", json.dumps(quad_gltf(data_uri, mode=6)))
# An accessor without a bufferView whose values come from sparse substitution, no indices.
sparse_values = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
sparse_indices = struct.pack("<3B", 0, 1, 2) + b"\0"
sparse_blob = sparse_indices + sparse_values
sparse_doc = {
    "asset": {"version": "2.0"},
    "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3",
                   "sparse": {"count": 3,
                              "indices": {"bufferView": 0, "componentType": 5121},
                              "values": {"bufferView": 1}}}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 4},
                    {"buffer": 0, "byteOffset": 4, "byteLength": 36}],
    "buffers": [{"byteLength": len(sparse_blob),
                 "uri": "data:application/octet-stream;base64," +
                        base64.b64encode(sparse_blob).decode()}],
}
write("gltf", "sparse.gltf", json.dumps(sparse_doc))
# A buffer URI that must be refused (outside the folder).
write("gltf", "escape.gltf", json.dumps(quad_gltf("../outside.bin")))

# --- OBJ
write("obj", "quad.obj", "# quad\no quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
      "f 1/1/1 2/1/1 3/1/1 4/1/1\n")
write("obj", "negative.obj", "v 0 0 0 1\nv +1 0 0\nv 0 1e0 0\r\ng g\ns off\nf -3//1 -2//1 -1//1 # c\n")
write("obj", "bom.obj", "\ufeffv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\nl 1 2\n")

# --- sketch: a back view, settings, and the edge of the limits.
write("sketch", "back.json", json.dumps({
    "format": "garmentsketch-sketch", "version": 1, "name": "s", "units": "m",
    "settings": {"join_distance": 0.02, "corner_angle_degrees": 30},
    "front": {"strokes": [[[-0.1, 1.0], [0.0, 0.5], [0.1, 1.0]], [[0.1, 1.0], [-0.1, 1.0]]]},
    "back": {"strokes": [[[0.1, 1.0], [-0.1, 1.0], [-1e-3, 9.5e1]]]}}))

# --- design: hand-given axes, skirt mode, material as linear RGB.
write("design", "axes.json", json.dumps({
    "format": "garmentsketch-design", "version": 1, "name": "d", "units": "m", "gap": 0.004,
    "axes": {"body": [[0, 0, 0], [0, 1.4, 0]], "left_arm": [[0.2, 1.4, 0], [0.8, 1.4, 0]],
             "right_arm": [[-0.2, 1.4, 0], [-0.8, 1.4, 0]], "hip_t": 0.5},
    "garments": [{"name": "g", "mode": "skirt", "material": {"preset": "cotton", "color": [1, 0.5, 0]},
                  "strokes": {"body": [[[0.2, 0.01], [0.6, 0.03]]],
                              "arms": [[[0.0, 0.02], [0.5, 0.03]]]}}]}))
