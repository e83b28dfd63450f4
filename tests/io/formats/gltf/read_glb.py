#!/usr/bin/env python3
"""An independent reader of relrad's glTF 2.0 binaries (struct + json, no glTF library).

Usage: read_glb.py FILE.glb VERTEX...
Checks the container against the glTF 2.0 specification's GLB rules (header, chunk types,
lengths, 4-byte alignment), the accessors against their buffer views (bounds, POSITION min/max,
indices in range) and prints one JSON object: counts, attribute names, the COLOR_0 range, the
bin edges of asset.extras.relrad, and for each VERTEX given its _RADIOSITY_* values joined into
one list of bins (W m^-2 nm^-1) and its POSITION. Exits 1 with a message on any violation."""
import json
import struct
import sys

COMPONENT = {5126: ("f", 4), 5125: ("I", 4), 5123: ("H", 2), 5121: ("B", 1)}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def fail(message):
    print("read_glb: " + message, file=sys.stderr)
    sys.exit(1)


def main():
    data = open(sys.argv[1], "rb").read()
    magic, version, length = struct.unpack_from("<III", data, 0)
    if magic != 0x46546C67 or version != 2:
        fail("not a glTF 2.0 binary")
    if length != len(data):
        fail(f"header length {length} != file size {len(data)}")
    json_length, json_type = struct.unpack_from("<II", data, 12)
    if json_type != 0x4E4F534A or json_length % 4:
        fail("first chunk must be JSON with a length multiple of 4")
    gltf = json.loads(data[20:20 + json_length].decode("utf-8"))
    bin_offset = 20 + json_length
    bin_length, bin_type = struct.unpack_from("<II", data, bin_offset)
    if bin_type != 0x004E4942 or bin_length % 4 or bin_offset + 8 + bin_length != len(data):
        fail("second chunk must be BIN, 4-byte aligned, ending the file")
    binary = data[bin_offset + 8:bin_offset + 8 + bin_length]
    if gltf["asset"]["version"] != "2.0" or gltf["buffers"][0]["byteLength"] > bin_length:
        fail("asset version or buffer length wrong")

    def accessor(index):
        a = gltf["accessors"][index]
        view = gltf["bufferViews"][a["bufferView"]]
        fmt, size = COMPONENT[a["componentType"]]
        n = WIDTH[a["type"]] * a["count"]
        start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
        if start % size or start + n * size > view.get("byteOffset", 0) + view["byteLength"]:
            fail(f"accessor {index} runs outside its buffer view")
        values = struct.unpack_from(f"<{n}{fmt}", binary, start)
        width = WIDTH[a["type"]]
        return a, [values[i:i + width] for i in range(0, n, width)]

    primitive = gltf["meshes"][0]["primitives"][0]
    attributes = primitive["attributes"]
    for name in attributes:
        if name not in ("POSITION", "NORMAL", "COLOR_0") and not name.startswith("_"):
            fail(f"attribute {name}: application-specific attributes must start with _")
    pa, positions = accessor(attributes["POSITION"])
    for c in range(3):
        lo, hi = min(p[c] for p in positions), max(p[c] for p in positions)
        if abs(lo - pa["min"][c]) > 0 or abs(hi - pa["max"][c]) > 0:
            fail("POSITION min/max do not match the data")
    vertices = len(positions)
    _, indices = accessor(primitive["indices"])
    if len(indices) % 3 or max(i[0] for i in indices) >= vertices:
        fail("indices not triangles within the vertices")
    _, colours = accessor(attributes["COLOR_0"])
    _, normals = accessor(attributes["NORMAL"])
    radiosity = sorted((int(n.split("_")[-1]), n) for n in attributes if n.startswith("_RADIOSITY_"))
    if [k for k, _ in radiosity] != list(range(len(radiosity))):
        fail("_RADIOSITY_k are not numbered 0, 1, 2, ...")
    lanes = [accessor(attributes[n])[1] for _, n in radiosity]
    relrad = gltf["asset"]["extras"]["relrad"]
    bins = len(relrad["bin_edges_nm"]) - 1
    out = {
        "vertices": vertices,
        "triangles": len(indices) // 3,
        "attributes": sorted(attributes),
        "colour_min": min(min(c) for c in colours),
        "colour_max": max(max(c) for c in colours),
        "normal_length_max_error": max(abs(sum(x * x for x in n) ** 0.5 - 1) for n in normals),
        "bin_edges_nm": relrad["bin_edges_nm"],
        "unlit": "KHR_materials_unlit" in gltf["materials"][0].get("extensions", {}),
        "vertex": {},
    }
    for v in map(int, sys.argv[2:]):
        values = [x for lane in lanes for x in lane[v]]
        out["vertex"][str(v)] = {"radiosity": values[:bins], "padding": values[bins:],
                                 "position": list(positions[v])}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
