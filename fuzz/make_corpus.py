#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpora into fuzz/corpus/<target>/ (kept in git; rerun after
changing a target's input layout). Small files crafted here plus the bundled heart example:
the fuzzer only needs one valid input of each format to start mutating from."""
import json, os, struct, zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ASSETS = os.path.join(HERE, "..", "assets", "heart")


def put(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def asset(name):
    with open(os.path.join(ASSETS, name), "rb") as f:
        return f.read()


V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
obj = "".join("v %g %g %g\n" % v for v in V) + "vt 0 0\nvn 0 0 1\ng a\n" + \
      "".join("f %d/1/1 %d %d\n" % tuple(i + 1 for i in f) for f in F)
ply_head = "ply\nformat %s 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
ply_ascii = ply_head % "ascii" + "element face 4\nproperty list uchar int vertex_indices\nend_header\n" + \
    "".join("%g %g %g\n" % v for v in V) + "".join("3 %d %d %d\n" % f for f in F)
ply_bin = (ply_head % "binary_little_endian" + "element face 4\nproperty list uchar int vertex_indices\nend_header\n").encode() + \
    b"".join(struct.pack("<3f", *v) for v in V) + b"".join(struct.pack("<B3i", 3, *f) for f in F)
off = "OFF\n4 4 6\n" + "".join("%g %g %g\n" % v for v in V) + "".join("3 %d %d %d\n" % f for f in F)
stl_ascii = "solid t\n" + "".join(
    "facet normal 0 0 0\nouter loop\n" + "".join("vertex %g %g %g\n" % V[i] for i in f) + "endloop\nendfacet\n" for f in F) + "endsolid t\n"
stl_bin = b"\0" * 80 + struct.pack("<I", 4) + b"".join(
    struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *V[i]) for i in f) + b"\0\0" for f in F)

# meshes: the first byte picks .obj .ply .off .stl .om (fuzz_mesh.cpp)
put("mesh", "tetra.obj", b"\0" + obj.encode())
put("mesh", "circle.obj", b"\0" + asset("circle.obj"))
put("mesh", "tetra_ascii.ply", b"\1" + ply_ascii.encode())
put("mesh", "tetra_binary.ply", b"\1" + ply_bin)
put("mesh", "tetra.off", b"\2" + off.encode())
put("mesh", "tetra_ascii.stl", b"\3" + stl_ascii.encode())
put("mesh", "tetra_binary.stl", b"\3" + stl_bin)

# clouds: the first byte picks .ply .xyz .txt (fuzz_cloud.cpp)
cloud_bin = ("ply\nformat binary_little_endian 1.0\nelement extra 1\nproperty uchar k\nelement vertex 3\n"
             "property double x\nproperty double y\nproperty double z\nproperty float nx\nproperty float ny\n"
             "property float nz\nend_header\n").encode() + b"\7" + b"".join(
    struct.pack("<3d3f", *v, 0, 0, 1) for v in V[:3])
put("cloud", "heart.ply", b"\0" + asset("heart.ply"))
put("cloud", "binary.ply", b"\0" + cloud_bin)
put("cloud", "tetra_faces.ply", b"\0" + ply_ascii.encode())
put("cloud", "points.xyz", b"\1" + b"# x y z\n0 0 0\n1 0 0\n0 1 0.5\n")
put("cloud", "normals.txt", b"\2" + b"0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n")


def png(w, h, depth, color, rows):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    raw = b"".join(b"\0" + r for r in rows)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, color, 0, 0, 0)) + \
        chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


rows16 = [b"".join(struct.pack(">H", 0 if (u + v) % 5 == 0 else 800 + 10 * u + v) for u in range(8)) for v in range(6)]
put("depth", "depth16.png", png(8, 6, 16, 0, rows16))
put("depth", "gray8.png", png(4, 4, 8, 0, [bytes(range(4))] * 4))
put("depth", "rgb8.png", png(2, 2, 8, 2, [bytes(6)] * 2))

put("camera", "camera.json", json.dumps({"fx": 500.0, "fy": 500.0, "cx": 3.5, "cy": 2.5, "width": 8,
                                          "height": 6, "depth_scale": 0.001}))
put("camera", "bad_key.json", '{"fx": 1, "fy": "x", "cx": 0}')

put("base_points", "ids.txt", "# vertex ids\n0\n3\n12\n15\n")
put("base_points", "named.txt", "0 nose_tip 5 1 0.1 0.2 0.3\n1 left_eye_corner 6 1 1 0 0\n2 mouth 9 0 nan nan nan\n3 chin 10 1 0 1 0\n")
put("base_points", "xyz.txt", "0 0 0\n3 0 0\n0 3 0\n1.5 1.5 1e-300\n")
put("base_points", "pixels.txt", "1 1\n2 3\n3 1\n")
put("base_points", "heart.txt", asset("base_heart.txt"))

put("spec", "default", "ratio+crossing+laplacian")
put("spec", "params", "closest:direction=mesh+distance+normal_angle+laplacian:base_weight=10,weight=0.03")
put("spec", "transfer", "displacement:smooth=6,frames=true")
put("spec", "dt", "deformation_transfer")
put("frame_pattern", "plain", "depth/frame_%04d.png")
put("frame_pattern", "literal_folder", "take%s/My%20take/f_%d.txt")
put("frame_pattern", "bad", "f_%s_d.png")
put("frame_pattern", "absolute", "/data/%09d")
