#!/usr/bin/python3
"""End-to-end test of `n3dmm import-neural3dmm`: builds a results folder in the reference code's format
(gbouritsas/Neural3DMM: the same file names, pickle keys, state-dict names and shapes, the dummy vertex as
the last row of every level and as index -1 in the spirals), with a network written here to the reference's
layer semantics, converts it with the n3dmm binary and compares the decodes.

Usage: neural3dmm_import_test.py N3DMM_BINARY SOURCE_DIR. Exit status 0 when every check holds.
"""
import json
import os
import pickle
import subprocess
import sys
import tempfile

import numpy as np
import scipy.sparse as sp
import torch

TOLERANCE = 1e-5


def subdivided(vertices, triangles):
    """Midpoint subdivision: the old vertices keep their indices, edge midpoints follow."""
    vertices = [tuple(v) for v in vertices]
    midpoint_of = {}
    parents = []
    out = []

    def midpoint(a, b):
        key = (min(a, b), max(a, b))
        if key not in midpoint_of:
            midpoint_of[key] = len(vertices)
            vertices.append(tuple((np.array(vertices[a]) + np.array(vertices[b])) / 2))
            parents.append(key)
        return midpoint_of[key]

    for a, b, c in triangles:
        ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
        out += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
    return np.array(vertices), out, parents


def components():
    """A closed octahedron blown up to a sphere and an open pyramid beside it (boundary: -1 slots)."""
    octahedron = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)
    octahedron_faces = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    pyramid = np.array([[3, 0.2, 0.9], [2, -1, 0], [4, -1, 0], [4, 1, 0], [2, 1, 0]], dtype=float)
    pyramid_faces = [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 1)]
    return [(octahedron, octahedron_faces, True), (pyramid, pyramid_faces, False)]


def hierarchy(levels):
    """Level 0 is the finest. Coarse vertices come first in every finer level of each component, so D
    selects and U interpolates edge midpoints."""
    per_component = []
    for vertices, faces, spherical in components():
        chain = [(vertices, faces, [])]
        for _ in range(levels - 1):
            v, f, parents = subdivided(chain[-1][0], chain[-1][1])
            if spherical:
                v = v / np.linalg.norm(v, axis=1, keepdims=True)
            chain.append((v, f, parents))
        per_component.append(chain[::-1])  # finest first
    meshes, offsets = [], []
    for level in range(levels):
        vertices, faces, starts = [], [], []
        for chain in per_component:
            starts.append(sum(len(v) for v in vertices))
            vertices.append(chain[level][0])
            faces += [tuple(x + starts[-1] for x in t) for t in chain[level][1]]
        meshes.append((np.concatenate(vertices), faces))
        offsets.append(starts)
    rng = np.random.default_rng(4)
    down, up = [], []
    for level in range(levels - 1):
        fine, coarse = len(meshes[level][0]), len(meshes[level + 1][0])
        d_rows, d_cols, u_rows, u_cols, u_values = [], [], [], [], []
        for c, chain in enumerate(per_component):
            coarse_count = len(chain[level + 1][0])
            fine_start, coarse_start = offsets[level][c], offsets[level + 1][c]
            for j in range(coarse_count):
                d_rows.append(coarse_start + j)
                d_cols.append(fine_start + j)
                # a kept vertex lies on its twin; an explicit zero third entry as the reference stores them
                u_rows += [fine_start + j] * 2
                u_cols += [coarse_start + j, coarse_start + (j + 1) % coarse_count]
                u_values += [1.0, 0.0]
            for k, (a, b) in enumerate(chain[level][2]):
                weight = 0.5 + 0.2 * (rng.random() - 0.5)
                u_rows += [fine_start + coarse_count + k] * 2
                u_cols += [coarse_start + a, coarse_start + b]
                u_values += [weight, 1 - weight]
        down.append(sp.csc_matrix((np.ones(len(d_rows)), (d_rows, d_cols)), shape=(coarse, fine)))
        up.append(sp.csc_matrix((u_values, (u_rows, u_cols)), shape=(fine, coarse)))
    adjacency = []
    for vertices, faces in meshes:
        rows, cols = [], []
        for t in faces:
            for k in range(3):
                rows += [t[k], t[(k + 1) % 3]]
                cols += [t[(k + 1) % 3], t[k]]
        adjacency.append(sp.csc_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(vertices), len(vertices))))
    return meshes, down, up, adjacency, [offsets[0][0], offsets[0][1]]


class ReferenceSpiralConv(torch.nn.Module):
    """The reference's layer: gather (index -1 reads the dummy last row), one linear map of the spiral-slot
    major, channel minor concatenation, the activation, then the dummy row zeroed."""

    def __init__(self, in_channels, spiral, out_channels, activation=True):
        super().__init__()
        self.spiral = spiral  # [V + 1, L], -1 = dummy, the dummy's own row all -1
        self.conv = torch.nn.Linear(in_channels * spiral.shape[1], out_channels)
        self.activation = activation

    def forward(self, x):
        batch, vertices, channels = x.shape
        gathered = x[:, self.spiral.reshape(-1), :].reshape(batch * vertices, -1)
        y = self.conv(gathered)
        if self.activation:
            y = torch.nn.functional.elu(y)
        y = y.view(batch, vertices, -1)
        mask = torch.ones(1, vertices, 1)
        mask[0, -1, 0] = 0
        return y * mask


class ReferenceAutoencoder(torch.nn.Module):
    def __init__(self, filters_enc, filters_dec, nz, sizes, spirals, down, up):
        super().__init__()
        self.down, self.up, self.sizes = down, up, sizes
        levels = len(sizes) - 1
        self.conv = torch.nn.ModuleList(
            [ReferenceSpiralConv(filters_enc[0][i], spirals[i], filters_enc[0][i + 1]) for i in range(levels)])
        self.fc_latent_enc = torch.nn.Linear((sizes[-1] + 1) * filters_enc[0][-1], nz)
        self.fc_latent_dec = torch.nn.Linear(nz, (sizes[-1] + 1) * filters_dec[0][0])
        layers = [ReferenceSpiralConv(filters_dec[0][i], spirals[levels - 1 - i], filters_dec[0][i + 1])
                  for i in range(levels - 1)]
        layers.append(ReferenceSpiralConv(filters_dec[0][levels - 1], spirals[0], filters_dec[0][levels]))
        layers.append(ReferenceSpiralConv(filters_dec[0][levels], spirals[0], filters_dec[1][levels], False))
        self.dconv = torch.nn.ModuleList(layers)
        self.channels = filters_dec[0][0]

    def encode(self, x):
        for i, layer in enumerate(self.conv):
            x = torch.matmul(self.down[i], layer(x))
        return self.fc_latent_enc(x.reshape(x.shape[0], -1))

    def decode(self, z):
        x = self.fc_latent_dec(z).view(z.shape[0], self.sizes[-1] + 1, self.channels)
        levels = len(self.sizes) - 1
        for i in range(levels):
            x = torch.matmul(self.up[levels - 1 - i], x)
            x = self.dconv[i](x)
        return self.dconv[levels](x)


def padded(matrix):
    dense = np.zeros((matrix.shape[0] + 1, matrix.shape[1] + 1))
    dense[:-1, :-1] = matrix.todense()
    dense[-1, -1] = 1
    return torch.from_numpy(dense).float()


def write_obj(path, vertices, faces):
    with open(path, "w") as obj:
        for v in vertices:
            obj.write("v %.17g %.17g %.17g\n" % tuple(v))
        for t in faces:
            obj.write("f %d %d %d\n" % tuple(x + 1 for x in t))


def read_obj_vertices(path):
    with open(path) as obj:
        return np.array([[float(x) for x in line.split()[1:4]] for line in obj if line.startswith("v ")],
                        dtype=np.float32)


def reference_network(source, levels=5, seed=3):
    """A network of the reference's layer semantics on the two-component hierarchy, its params and matrices."""
    sys.path.insert(0, os.path.join(source, "tools", "neural3dmm"))
    import neural3dmm_reader as reader

    torch.manual_seed(seed)
    meshes, down, up, adjacency, references = hierarchy(levels)
    params = {"generative_model": "autoencoder", "name": "", "nz": 16, "ds_factors": [4, 4, 4, 4],
              "filter_sizes_enc": [[3, 16, 32, 64, 128], [[], [], [], [], []]],
              "filter_sizes_dec": [[128, 64, 32, 32, 16], [[], [], [], [], 3]],
              "step_sizes": [2, 2, 1, 1, 1], "dilation": [2, 2, 1, 1, 1], "seed": 2, "loss": "l1",
              "downsample_directory": "/path/to/dataset/root_dir/SYNTH/template/COMA_downsample",
              "data": "/path/to/dataset/root_dir/SYNTH/preprocessed/"}
    # The reference's spirals, by the rules the importer's reader implements (checked against a
    # transcription of the reference's spiral code on n3dmm's default template: identical for 1-3 rings).
    level_references = [references] + [[int(np.argmin(np.sum((meshes[l][0] - meshes[0][0][r]) ** 2, axis=1)))
                                         for r in references] for l in range(1, levels)]
    spirals = []
    for level, (vertices, faces) in enumerate(meshes):
        table = reader.level_spirals(vertices, reader.adjacency_lists(adjacency[level]), faces,
                                     level_references[level], params["step_sizes"][level], params["dilation"][level])
        with_dummy = np.vstack([table, -np.ones((1, table.shape[1]))])
        spirals.append(torch.from_numpy(with_dummy).long())
    sizes = [len(m[0]) for m in meshes]
    model = ReferenceAutoencoder(params["filter_sizes_enc"], params["filter_sizes_dec"], params["nz"], sizes, spirals,
                                 [padded(d) for d in down], [padded(u) for u in up])
    with torch.no_grad():
        for parameter in model.parameters():  # larger than the default init: every path matters
            parameter.mul_(2.0)
    padding_slots = [int((s[:-1] == -1).sum()) for s in spirals]
    return {"model": model, "params": params, "meshes": meshes, "down": down, "up": up, "adjacency": adjacency,
            "references": references, "sizes": sizes, "padding_slots": padding_slots}


def write_reference_folder(root, network, runs=("latent_16",)):
    """The reference's layout under root (its root_dir/DATASET): template/, template/COMA_downsample/,
    preprocessed/, results/spirals_autoencoder/<run>/checkpoints/ for every run. Returns the files' paths."""
    meshes, sizes = network["meshes"], network["sizes"]
    paths = {"root": root, "template": os.path.join(root, "template", "template.obj"),
             "matrices": os.path.join(root, "template", "COMA_downsample", "downsampling_matrices.pkl"),
             "data": os.path.join(root, "preprocessed")}
    for folder in (os.path.dirname(paths["matrices"]), paths["data"]):
        os.makedirs(folder, exist_ok=True)
    for run in runs:
        checkpoints = os.path.join(root, "results", "spirals_autoencoder", run, "checkpoints")
        os.makedirs(checkpoints, exist_ok=True)
        paths.setdefault("run", os.path.dirname(checkpoints))
        paths.setdefault("checkpoint", os.path.join(checkpoints, "checkpoint.pth.tar"))
        paths.setdefault("params", os.path.join(checkpoints, "_params.json"))
        torch.save({"epoch": 299, "autoencoder_state_dict": network["model"].state_dict(), "optimizer_state_dict": {},
                    "scheduler_state_dict": {}}, os.path.join(checkpoints, "checkpoint.pth.tar"),
                   _use_new_zipfile_serialization=False)
        with open(os.path.join(checkpoints, "_params.json"), "w") as handle:
            json.dump(network["params"], handle)
    write_obj(paths["template"], meshes[0][0], meshes[0][1])
    matrices = {"M_verts_faces": [(v, np.array(f, dtype=np.uint32)) for v, f in meshes], "A": network["adjacency"],
                "D": network["down"], "U": network["up"], "F": [np.array(f, dtype=np.int64) for _, f in meshes[1:]]}
    with open(paths["matrices"], "wb") as handle:
        pickle.dump(matrices, handle, protocol=2)
    rng = np.random.default_rng(5)
    network["mean"] = rng.normal(0, 0.1, (sizes[0], 3)).astype(np.float32)
    network["std"] = rng.uniform(0.5, 2.0, (sizes[0], 3)).astype(np.float32)
    np.save(os.path.join(paths["data"], "mean.npy"), network["mean"])
    np.save(os.path.join(paths["data"], "std.npy"), network["std"])
    return paths


def main(binary, source):
    network = reference_network(source)
    model, params, sizes, references = network["model"], network["params"], network["sizes"], network["references"]
    padding_slots = network["padding_slots"]
    assert padding_slots[3] > 0, "the first decoder convolution must read the dummy vertex somewhere"

    with tempfile.TemporaryDirectory(prefix="n3dmm-neural3dmm-") as root:
        paths = write_reference_folder(root, network)
        results = os.path.dirname(paths["checkpoint"])
        template = os.path.dirname(paths["template"])
        data = paths["data"]
        mean, std = network["mean"], network["std"]
        rng = np.random.default_rng(6)

        out = os.path.join(root, "imported.n3dmm")
        command = [binary, "import-neural3dmm", root, "--out", out,
                   "--reference-vertices", ",".join(str(r) for r in references)]
        result = subprocess.run(command, capture_output=True, text=True)
        print(result.stdout + result.stderr, end="")
        if result.returncode != 0:
            print("FAIL: import exited with %d" % result.returncode)
            return 1

        codes = torch.randn(6, params["nz"])
        with torch.no_grad():
            expected = model.decode(codes)[:, :-1] * torch.from_numpy(std) + torch.from_numpy(mean)
        worst = 0.0
        for k in range(codes.shape[0]):
            mesh = os.path.join(root, "decoded%d.obj" % k)
            z = ",".join(repr(float(np.float32(v))) for v in codes[k].numpy())
            decoded = subprocess.run([binary, "decode", "--model", out, "--z", z, "--out", mesh],
                                     capture_output=True, text=True)
            if decoded.returncode != 0:
                print("FAIL: decode exited with %d: %s" % (decoded.returncode, decoded.stderr))
                return 1
            difference = np.abs(read_obj_vertices(mesh) - expected[k].numpy()).max()
            worst = max(worst, float(difference))
        scale = float(expected.abs().max())
        print("decodes of %d codes, %d vertices: max abs difference %.3g (outputs up to %.3g); padding slots per "
              "level %s" % (codes.shape[0], sizes[0], worst, scale, padding_slots))
        if not worst <= TOLERANCE:
            print("FAIL: max abs difference %.3g > %g" % (worst, TOLERANCE))
            return 1

        # With the run's data (the reference's preprocessed arrays): latent statistics, PCA, test errors, samples.
        train = (mean + std * rng.normal(0, 0.3, (40, sizes[0], 3))).astype(np.float32)
        test = (mean + std * rng.normal(0, 0.3, (10, sizes[0], 3))).astype(np.float32)
        np.save(os.path.join(data, "train.npy"), train)
        np.save(os.path.join(data, "test.npy"), test)
        with_data = subprocess.run(command + ["--train", os.path.join(data, "train.npy"), "--test",
                                              os.path.join(data, "test.npy"), "--template",
                                              os.path.join(template, "template.obj"), "--samples", "4"],
                                   capture_output=True, text=True)
        print(with_data.stdout + with_data.stderr, end="")
        if with_data.returncode != 0 or "PCA" not in with_data.stdout:
            print("FAIL: import with the run's data gave %d" % with_data.returncode)
            return 1
        evaluated = subprocess.run([binary, "eval", "--model", out], capture_output=True, text=True)
        print(evaluated.stdout + evaluated.stderr, end="")
        if evaluated.returncode != 0 or "PCA" not in evaluated.stdout:
            print("FAIL: eval of the imported model with its sample meshes gave %d" % evaluated.returncode)
            return 1

        # Refusals: a folder without the checkpoint, and an architecture n3dmm cannot hold.
        os.rename(os.path.join(results, "checkpoint.pth.tar"), os.path.join(results, "other.pth.tar"))
        missing = subprocess.run(command, capture_output=True, text=True)
        if missing.returncode != 1 or "checkpoint.pth.tar" not in missing.stderr:
            print("FAIL: a folder without checkpoint.pth.tar gave %d: %s" % (missing.returncode, missing.stderr))
            return 1
        os.rename(os.path.join(results, "other.pth.tar"), os.path.join(results, "checkpoint.pth.tar"))
        params["filter_sizes_enc"][1][2] = 32
        with open(os.path.join(results, "_params.json"), "w") as handle:
            json.dump(params, handle)
        extra = subprocess.run(command, capture_output=True, text=True)
        if extra.returncode != 1 or "extra convolution" not in extra.stderr:
            print("FAIL: an extra convolution gave %d: %s" % (extra.returncode, extra.stderr))
            return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
