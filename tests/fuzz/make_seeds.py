#!/usr/bin/env python3
"""Writes the committed seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/): a few small valid
inputs of each format, and a few near-misses, so that the fuzzers start from the parsers' interesting paths."""
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def put(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def points(pts, fmt="<ffff"):
    return b"".join(struct.pack(fmt, *p) for p in pts)


put("velodyne_bin", "two_points", points([(1.5, -2.0, 0.3, 0.25), (10.0, 4.0, -1.7, 0.9)]))
put("velodyne_bin", "non_finite", points([(math.nan, 0, 0, 0), (math.inf, 1, 2, 0.5), (3, 4, 5, 0.1)]))
put("velodyne_bin", "xyz_only", points([(1, 2, 3), (4, 5, 6)], "<fff"))
put("velodyne_bin", "odd_size", points([(1, 2, 3, 4)]) + b"\x00")
put("velodyne_bin", "empty", b"")

P = "7.188560e+02 0.000000e+00 6.071928e+02 {} 0.000000e+00 7.188560e+02 1.852157e+02 0.000000e+00 " \
    "0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00"
TR = "4.276802e-04 -9.999672e-01 -8.084491e-03 -1.198459e-02 -7.210626e-03 8.081198e-03 -9.999413e-01 " \
     "-5.403984e-02 9.999738e-01 4.859485e-04 7.206933e-03 -2.921968e-01"
put("calib", "kitti", "".join(f"P{i}: {P.format('0.000000e+00')}\n" for i in range(4)) + f"Tr: {TR}\n")
put("calib", "velo_to_cam", f"P0: {P.format('0.0')}\nTr_velo_to_cam: {TR}\n")
put("calib", "not_rigid", "Tr: 2 0 0 0 0 1 0 0 0 0 1 0\n")
put("calib", "short_line", "P0: 1 2 3\nTr: 1 0 0\n")

put("times", "kitti", "0.000000e+00\n1.036594e-01\n2.073074e-01\n3.109668e-01\n")
put("times", "decreasing", "0.0\n0.2\n0.1\n")
put("times", "garbage", "0.0\nabc\n")

I = "1 0 0 0 0 1 0 0 0 0 1 0"
put("poses", "kitti", f"{I}\n1.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 "
                      "0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 1.2e+00\n")
put("poses", "not_rigid", f"{I}\n1 0 0 0 0 1 0 0 0 0 2 0\n")
put("poses", "eleven", "1 0 0 0 0 1 0 0 0 0 1\n")
put("poses", "frames", "0\n5\n10\n15\n")


def safetensors(tensors, metadata):
    header, blob = {"__metadata__": metadata}, b""
    for name, (shape, values) in tensors.items():
        data = struct.pack(f"<{len(values)}f", *values)
        header[name] = {"dtype": "F32", "shape": shape, "data_offsets": [len(blob), len(blob) + len(data)]}
        blob += data
    h = json.dumps(header, separators=(",", ":")).encode()
    return struct.pack("<Q", len(h)) + h + blob


# The smallest model of the network's architecture (matcher/model.cpp, model_tensor_specs): 1 point a
# pillar, feature_dim 2, one positional layer of width 2, one attention layer, one head.
F, IN = 2, 11
model = {}


def linear(name, out, inp):
    model[name + ".weight"] = ([out, inp], [0.1] * (out * inp))
    model[name + ".bias"] = ([out], [0.0] * out)


def bn(name, ch):
    for p, v in ((".weight", 1.0), (".bias", 0.0), (".running_mean", 0.0), (".running_var", 1.0)):
        model[name + p] = ([ch], [v] * ch)


linear("pillar_encoder.linear", F, IN)
bn("pillar_encoder.bn", F)
linear("positional_encoder.0.linear", 2, 3)
bn("positional_encoder.0.bn", 2)
linear("positional_encoder.1.linear", F, 2)
for p in ("query", "key", "value", "merge"):
    linear(f"graph.0.{p}", F, F)
linear("final_projection", F, F)
model["bin_score"] = ([], [1.0])
meta = {"format": "stickypillars", "points_per_pillar": "1", "point_features": "11", "feature_dim": "2",
        "positional_widths": "2", "layers": "1", "heads": "1", "bn_eps": "0.000010", "position_scale": "1.0"}
put("weights", "tiny_model", safetensors(model, meta))
put("weights", "one_tensor", safetensors({"bin_score": ([], [1.0])}, {"format": "stickypillars"}))
put("weights", "truncated", safetensors(model, meta)[:200])


def raw_header(header):
    h = json.dumps(header).encode()
    return struct.pack("<Q", len(h)) + h


# Found by hand beside the fuzzer (tests/test_fuzz_regressions.cpp): element counts that overflow int64,
# a byte count that wraps to the offsets' 0, metadata whose input_dim() overflows int.
put("weights", "numel_overflow", raw_header({"t": {"dtype": "F32", "shape": [2**32, 2**32, 4], "data_offsets": [0, 0]}}))
put("weights", "wrapped_byte_count", raw_header({"t": {"dtype": "F32", "shape": [2**62], "data_offsets": [0, 0]}}))
put("weights", "huge_points_per_pillar", safetensors(model, dict(meta, points_per_pillar="1000000000")))

put("config", "keys", "frontend: cv\nmin_feature_points: 50\nmapping:\n  line_leaf: 0.3\n  solver:\n"
                      "    max_iterations: 3\nstickypillars:\n  matcher:\n    keypoints:\n      count: 300\n")
put("config", "unknown_key", "mapping:\n  plane_lef: 0.8\n")
put("config", "out_of_range", "features:\n  sectors: 0\n")
put("config", "types", "frontend: [1, 2]\nfeatures: 3\nodometry:\n  nearby_rings: abc\n")
