"""Writes a model as safetensors (matcher/safetensors.hpp) for the C++ loader: float32 tensors named as in
the state dict (BatchNorm's num_batches_tracked dropped), the model's dimensions as string metadata.
Written here with the standard library: Debian has no python3-safetensors."""
import json
import struct

import numpy as np
import torch


FOLDED = "pillar_encoder.linear.weight"  # W / pillar_scale (model.PILLAR_FEATURE_SCALE) in the file


def state_tensors(model):
    out = {}
    for name, t in model.state_dict().items():
        if name.endswith("num_batches_tracked"):
            continue
        if name == FOLDED:
            t = t / model.pillar_scale[None, : t.shape[1]]
        out[name] = t.detach().to(torch.float32).cpu().numpy()
    return out


def write_safetensors(path, tensors, metadata):
    header = {"__metadata__": dict(metadata)}
    offset = 0
    blobs = []
    for name in sorted(tensors):
        a = np.ascontiguousarray(tensors[name], dtype="<f4")
        blob = a.tobytes()
        header[name] = {"dtype": "F32", "shape": list(a.shape), "data_offsets": [offset, offset + len(blob)]}
        offset += len(blob)
        blobs.append(blob)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * ((8 - len(text) % 8) % 8)  # the format pads the header to 8 bytes
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for b in blobs:
            f.write(b)
    import os
    os.replace(tmp, path)  # a reader never sees half a file


def export_model(model, path, extra_metadata=None):
    meta = model.dims.metadata()
    meta.update({k: str(v) for k, v in (extra_metadata or {}).items()})
    write_safetensors(path, state_tensors(model), meta)


def read_safetensors(path):
    """(tensors as numpy, metadata): for round-trip tests."""
    with open(path, "rb") as f:
        (size,) = struct.unpack("<Q", f.read(8))
        header = json.loads(f.read(size))
        data = f.read()
    meta = header.pop("__metadata__", {})
    tensors = {}
    for name, h in header.items():
        b, e = h["data_offsets"]
        tensors[name] = np.frombuffer(data[b:e], dtype="<f4").reshape(h["shape"])
    return tensors, meta


def load_into(model, path):
    tensors, _ = read_safetensors(path)
    state = model.state_dict()
    for name, a in tensors.items():
        t = torch.from_numpy(a.copy()).reshape(state[name].shape)
        state[name].copy_(t * model.pillar_scale[None, : t.shape[1]] if name == FOLDED else t)
