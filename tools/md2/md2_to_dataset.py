#!/usr/bin/python3
"""Turns the frames of a Quake II .md2 animation into an n3dmm dataset (the Neural3DMM layout).

Every frame of an MD2 file moves the same vertices under the same triangles, so the frames are meshes in
one topology: real, hand-animated data (walks, jumps, gestures) for checking a model outside the
procedural faces. Frame i is a test mesh when i % test_every == test_every - 1 (the paper's
interpolation protocol: every 10th frame), the others train.

usage: md2_to_dataset.py ANIMATION.md2 OUT_DIR [--test-every N]
writes OUT_DIR/template.obj (frame 0), train.npy, test.npy (float32, N x V x 3), labels.txt
Needs only Debian's python3-numpy.
"""
import argparse
import os
import struct
import sys
import tempfile

import numpy as np

HEADER = struct.Struct("<4s16i")


def read_md2(path):
    with open(path, "rb") as stream:
        data = stream.read()
    if len(data) < HEADER.size:
        raise ValueError(f"{path}: {len(data)} bytes, shorter than an MD2 header ({HEADER.size})")
    (ident, version, _skin_w, _skin_h, frame_size, _skins, vertex_count, _st_count, triangle_count, _gl,
     frame_count, _ofs_skins, _ofs_st, ofs_triangles, ofs_frames, _ofs_gl, ofs_end) = HEADER.unpack_from(data)
    if ident != b"IDP2" or version != 8:
        raise ValueError(f"{path}: expected an MD2 file (IDP2, version 8), got {ident!r} version {version}")
    if ofs_end > len(data) or ofs_triangles + 12 * triangle_count > len(data) or \
            ofs_frames + frame_size * frame_count > len(data) or frame_size < 40 + 4 * vertex_count:
        raise ValueError(f"{path}: the header's offsets run past the file's {len(data)} bytes")
    triangles = np.frombuffer(data, dtype="<i2", count=6 * triangle_count, offset=ofs_triangles)
    triangles = triangles.reshape(triangle_count, 6)[:, :3].astype(np.int64)
    if triangles.min() < 0 or triangles.max() >= vertex_count:
        raise ValueError(f"{path}: a triangle names a vertex outside 0..{vertex_count - 1}")
    frames = np.empty((frame_count, vertex_count, 3), dtype=np.float32)
    names = []
    for f in range(frame_count):
        base = ofs_frames + f * frame_size
        scale = np.frombuffer(data, dtype="<f4", count=3, offset=base)
        translate = np.frombuffer(data, dtype="<f4", count=3, offset=base + 12)
        names.append(data[base + 24:base + 40].split(b"\0")[0].decode("ascii", "replace"))
        packed = np.frombuffer(data, dtype=np.uint8, count=4 * vertex_count, offset=base + 40)
        frames[f] = packed.reshape(vertex_count, 4)[:, :3] * scale + translate
    # MD2 is z up; n3dmm shows y up.
    frames = frames[:, :, [0, 2, 1]] * np.array([1, 1, -1], dtype=np.float32)
    # Drop degenerate triangles (a vertex used twice), which no mesh format keeps.
    keep = (triangles[:, 0] != triangles[:, 1]) & (triangles[:, 1] != triangles[:, 2]) & \
           (triangles[:, 0] != triangles[:, 2])
    return frames, triangles[keep], names


def write_atomically(path, write):
    folder = os.path.dirname(path) or "."
    handle, temporary = tempfile.mkstemp(dir=folder, prefix=".tmp-")
    try:
        with os.fdopen(handle, "wb") as stream:
            write(stream)
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("md2")
    parser.add_argument("out")
    parser.add_argument("--test-every", type=int, default=10)
    arguments = parser.parse_args()
    if arguments.test_every < 2:
        parser.error("--test-every: expected at least 2")
    try:
        frames, triangles, names = read_md2(arguments.md2)
    except (OSError, ValueError) as error:
        sys.exit(f"md2_to_dataset: {error}")
    os.makedirs(arguments.out, exist_ok=True)
    test = np.array([i % arguments.test_every == arguments.test_every - 1 for i in range(len(frames))])

    def obj(stream):
        for x, y, z in frames[0]:
            stream.write(f"v {x:.6f} {y:.6f} {z:.6f}\n".encode())
        for a, b, c in triangles + 1:
            stream.write(f"f {a} {c} {b}\n".encode())  # MD2 winds clockwise

    write_atomically(os.path.join(arguments.out, "template.obj"), obj)
    write_atomically(os.path.join(arguments.out, "train.npy"), lambda s: np.save(s, frames[~test]))
    write_atomically(os.path.join(arguments.out, "test.npy"), lambda s: np.save(s, frames[test]))
    write_atomically(os.path.join(arguments.out, "labels.txt"),
                     lambda s: s.write("".join(f"{i} {n} {'test' if t else 'train'}\n"
                                               for i, (n, t) in enumerate(zip(names, test))).encode()))
    print(f"{arguments.md2}: {len(frames)} frames of {frames.shape[1]} vertices, {len(triangles)} triangles; "
          f"wrote {int((~test).sum())} train and {int(test.sum())} test meshes to {arguments.out}")


if __name__ == "__main__":
    main()
