#!/usr/bin/python3
"""Reads a results folder of the reference Neural3DMM PyTorch code (gbouritsas/Neural3DMM) and writes what a
converted model needs as plain .npy arrays plus manifest.json, for `n3dmm import-neural3dmm`.

The reference keeps its spirals out of the checkpoint and recomputes them from the template and the
hierarchy's matrices at every start, so this reader recomputes them by the reference's rules: its start
vertex (Dijkstra predecessor toward the reference point, float64 edge lengths, ties to the smaller
predecessor), its ring walks (counter-clockwise in the face winding; at a boundary the walk returns to
the start and continues the other way after one -1), its dilation over the padded list, and its length
int(mean + 2 std). Index -1 is the dummy vertex; converted, it becomes the level's vertex count.

Usage: neural3dmm_reader.py RESULTS_DIR OUT_DIR [--reference-vertices I,J,...]
Needs Debian's python3-torch, python3-numpy and python3-scipy. Exits 1 with one line on stderr on failure.
"""
import argparse
import heapq
import json
import math
import os
import pickle
import sys

import numpy as np


class ReadError(Exception):
    pass


def find_file(root, name, suffix=False):
    """The shallowest file under root called name (or ending in name): results folders nest it."""
    best = None
    for folder, _, files in os.walk(root):
        for entry in sorted(files):
            if entry == name or (suffix and entry.endswith(name)):
                path = os.path.join(folder, entry)
                depth = path.count(os.sep)
                if best is None or depth < best[0]:
                    best = (depth, path)
    if best is None:
        raise ReadError("%s: no %s%s found" % (root, "*" if suffix else "", name))
    return best[1]


def read_obj_triangles(path):
    triangles = []
    with open(path, "r", encoding="utf-8", errors="replace") as obj:
        for number, line in enumerate(obj, 1):
            words = line.split()
            if not words or words[0] != "f":
                continue
            corners = [int(word.split("/")[0]) for word in words[1:]]
            if len(corners) != 3:
                raise ReadError("%s: line %d: expected a triangle, got %d corners" % (path, number, len(corners)))
            triangles.append(tuple(c - 1 if c > 0 else c for c in corners))
    return triangles


# ----------------------------------------------------------------------------------------------------
# Spirals by the reference's rules.

def predecessors_toward(vertices, neighbours, references):
    """Per vertex, the previous vertex on its shortest path from a reference (None when unreachable).
    One search per reference in turn over shared results, a later search overwriting what it reaches."""
    previous = [None] * len(vertices)
    for reference in references:
        settled = set()
        queue = [(0.0, reference, -1)]
        while queue and len(settled) < len(vertices):
            distance, vertex, parent = heapq.heappop(queue)
            if vertex in settled:
                continue
            settled.add(vertex)
            previous[vertex] = None if parent < 0 else parent
            for other in neighbours[vertex]:
                if other not in settled:
                    step = math.sqrt(float(np.sum(np.square(vertices[vertex] - vertices[other]))))
                    heapq.heappush(queue, (distance + step, other, vertex))
    return previous


def directed_edge(triangle, a, b):
    return (triangle[0] == a and triangle[1] == b) or (triangle[1] == a and triangle[2] == b) or \
           (triangle[2] == a and triangle[0] == b)


def walk_ring(start, fan, seen, leads_in, others):
    """One ring: from start through the fan's triangles (consumed as used), counter-clockwise first; where
    it stops short of closing, back from start the other way, those vertices in reverse before one -1
    (after the ring when the first half was a single vertex facing the open side)."""
    ring = [start]
    seen.add(start)
    faces_start = False
    while fan:
        current = ring[-1]
        touching = fan.candidates(current)
        if not touching:
            break
        if len(ring) == 1:
            faces_start = leads_in(touching[0], current)
            if len(touching) >= 2:
                chosen = touching[0] if faces_start else touching[1]
                following = others(chosen, current)[0]
                fan.remove(chosen)
                ring.append(following)
                seen.add(following)
            else:
                break
        else:
            following = others(touching[0], current)
            fan.remove(touching[0])
            if not following:
                break
            if following[0] not in seen:
                ring.append(following[0])
                seen.add(following[0])
    insert_at = len(ring)
    in_order = faces_start and len(ring) == 1
    stepped = False
    current = start
    while fan:
        touching = fan.candidates(current)
        if len(touching) != 1:
            break
        stepped = True
        following = others(touching[0], current)
        fan.remove(touching[0])
        if following and following[0] not in seen:
            ring.insert(insert_at, following[0])
            seen.add(following[0])
            if in_order:
                insert_at = len(ring)
            current = following[0]
    if stepped:
        ring.insert(insert_at, -1)
    return ring


class FaceOrderFan:
    """The centre's triangles in face order: the first ring's walk."""

    def __init__(self, triangles, triangles_of):
        self.remaining = list(triangles)
        self.triangles_of = triangles_of

    def __bool__(self):
        return bool(self.remaining)

    def candidates(self, vertex):
        return [t for t in self.remaining if t in self.triangles_of[vertex]]

    def remove(self, triangle):
        self.remaining.remove(triangle)


class StripFan:
    """The strip between a ring and the next (triangles with one visited vertex), in set order as the
    reference iterates it."""

    def __init__(self, strip, triangles_of):
        self.remaining = strip
        self.triangles_of = triangles_of

    def __bool__(self):
        return bool(self.remaining)

    def candidates(self, vertex):
        return list(self.remaining.intersection(set(self.triangles_of[vertex])))

    def remove(self, triangle):
        self.remaining.remove(triangle)


def vertex_spiral(centre, start, rings, neighbours, triangles_of):
    spiral = [centre]
    seen = {centre}
    if start is None:
        return spiral
    ring = walk_ring(start, FaceOrderFan(triangles_of[centre], triangles_of), seen,
                     lambda t, v: directed_edge(t, centre, v),
                     lambda t, v: [p for p in t if p != v and p != centre])
    spiral += ring
    for _ in range(rings - 1):
        if not ring:
            break
        outward = set()
        for w in ring:
            if w != -1:
                outward.update(u for u in neighbours[w] if u not in seen)
        strip = set()
        base = None
        for u in outward:
            for t in triangles_of[u]:
                if sum(1 for x in t if x in seen) == 1:
                    strip.add(t)
                elif ring[0] in t and ring[-1] in t:
                    base = t
        touches = lambda v: bool(strip.intersection(set(triangles_of[v])))
        start_next = None
        if base is not None:
            apex = [x for x in base if x != ring[0] and x != ring[-1]][0]
            if touches(apex):
                start_next = apex
        if start_next is None:
            for r in range(len(ring) - 1):
                if ring[r] == -1 or ring[r + 1] == -1:
                    continue
                for t in [t for t in triangles_of[ring[r]] if t in triangles_of[ring[r + 1]]]:
                    fresh = [x for x in t if x not in seen]
                    if fresh and touches(fresh[0]):
                        start_next = fresh[0]
                        break
                if start_next is not None:
                    break
        if start_next is None:
            break
        ring = walk_ring(start_next, StripFan(strip, triangles_of), seen,
                         lambda t, v: any(t[k] in seen and t[(k + 1) % 3] == v for k in range(3)),
                         lambda t, v: [p for p in t if p != v and p not in seen])
        spiral += ring
    return spiral


def level_spirals(vertices, neighbours, triangles, references, rings, dilation):
    triangles_of = [[] for _ in range(len(vertices))]
    for t in triangles:
        for v in t:
            triangles_of[v].append(t)
    previous = predecessors_toward(vertices, neighbours, references)
    spirals = []
    for v in range(len(vertices)):
        if v in references:
            start, nearest = None, math.inf
            for w in neighbours[v]:
                d = float(np.sum(np.square(vertices[v] - vertices[w])))
                if d < nearest:
                    start, nearest = w, d
        else:
            start = previous[v]
        spiral = vertex_spiral(v, start, rings, neighbours, triangles_of)
        if dilation > 1:
            spiral = spiral[:1] + spiral[1::dilation]
        spirals.append(spiral)
    lengths = np.array([len(s) for s in spirals])
    length = int(lengths.mean() + 2 * lengths.std())
    table = np.full((len(vertices), length), -1.0)
    for v, spiral in enumerate(spirals):
        kept = spiral[:length]
        table[v, :len(kept)] = kept
    return table


# ----------------------------------------------------------------------------------------------------

def adjacency_lists(matrix):
    """Each row's non-zero columns, ascending."""
    rows = matrix.tocsr().copy()
    rows.eliminate_zeros()
    rows.sort_indices()
    return [[int(c) for c in rows.indices[rows.indptr[v]:rows.indptr[v + 1]]] for v in range(rows.shape[0])]


def sparse_triplets(matrix):
    coo = matrix.tocoo()
    keep = coo.data != 0
    return np.stack([coo.row[keep], coo.col[keep], coo.data[keep]], axis=1).astype(np.float64)


def convert(results, out, reference_vertices):
    import torch

    checkpoint_path = find_file(results, "checkpoint.pth.tar")
    params_path = find_file(results, "_params.json", suffix=True)
    template_path = find_file(results, "template.obj")
    matrices_path = find_file(results, "downsampling_matrices.pkl")
    mean_path = find_file(results, "mean.npy")
    std_path = find_file(results, "std.npy")

    with open(params_path, "r", encoding="utf-8") as handle:
        params = json.load(handle)
    for key in ("filter_sizes_enc", "filter_sizes_dec", "nz", "ds_factors", "step_sizes"):
        if key not in params:
            raise ReadError("%s: missing key '%s'" % (params_path, key))
    try:
        checkpoint = torch.load(checkpoint_path, map_location="cpu")
    except Exception as error:  # torch reports format problems in many exception types
        raise ReadError("%s: not a readable PyTorch checkpoint (%s)" % (checkpoint_path, error))
    if not isinstance(checkpoint, dict) or "autoencoder_state_dict" not in checkpoint:
        raise ReadError("%s: expected a dict with 'autoencoder_state_dict'" % checkpoint_path)
    with open(matrices_path, "rb") as handle:
        try:
            matrices = pickle.load(handle, encoding="latin1")
        except Exception as error:
            raise ReadError("%s: not a readable pickle (%s)" % (matrices_path, error))
    for key in ("M_verts_faces", "A", "D", "U", "F"):
        if key not in matrices:
            raise ReadError("%s: missing key '%s'" % (matrices_path, key))

    levels = len(matrices["M_verts_faces"])
    if len(matrices["A"]) != levels or len(matrices["D"]) != levels - 1 or len(matrices["U"]) != levels - 1 or \
            len(matrices["F"]) != levels - 1:
        raise ReadError("%s: expected %d adjacency, %d D, U and F entries" % (matrices_path, levels, levels - 1))
    step_sizes = list(params["step_sizes"])
    dilation = list(params.get("dilation") or [1] * levels)
    if len(step_sizes) != levels or len(dilation) != levels:
        raise ReadError("%s: step_sizes and dilation need %d values (one per level)" % (params_path, levels))

    vertices = [np.asarray(v, dtype=np.float64) for v, _ in matrices["M_verts_faces"]]
    triangles = [read_obj_triangles(template_path)] + [[tuple(int(x) for x in f) for f in np.asarray(faces)]
                                                       for faces in matrices["F"]]
    neighbours = [adjacency_lists(a) for a in matrices["A"]]
    for level in range(levels):
        if len(neighbours[level]) != len(vertices[level]):
            raise ReadError("%s: level %d: adjacency of %d vertices for %d vertices" %
                            (matrices_path, level, len(neighbours[level]), len(vertices[level])))
    if reference_vertices is None:
        reference_vertices = params.get("reference_points", [None])[0]
    if not reference_vertices:
        raise ReadError("%s: the reference points are not recorded (the reference code sets them in its notebook): "
                        "give --reference-vertices, one per connected component" % params_path)
    for r in reference_vertices:
        if not 0 <= r < len(vertices[0]):
            raise ReadError("reference vertex %d is outside 0..%d" % (r, len(vertices[0]) - 1))
    references = [list(reference_vertices)]
    for level in range(1, levels):
        references.append([int(np.argmin(np.sum(np.square(vertices[level] - vertices[0][r]), axis=1)))
                           for r in reference_vertices])

    os.makedirs(out, exist_ok=True)
    lengths = []
    for level in range(levels):
        table = level_spirals(vertices[level], neighbours[level], triangles[level], references[level],
                              int(step_sizes[level]), int(dilation[level]))
        lengths.append(int(table.shape[1]))
        np.save(os.path.join(out, "spirals%d.npy" % level), table)
        np.save(os.path.join(out, "vertices%d.npy" % level), vertices[level])
        np.save(os.path.join(out, "triangles%d.npy" % level), np.asarray(triangles[level], dtype=np.float64))
    for level in range(levels - 1):
        np.save(os.path.join(out, "down%d.npy" % level), sparse_triplets(matrices["D"][level]))
        np.save(os.path.join(out, "up%d.npy" % level), sparse_triplets(matrices["U"][level]))
    mean, std = np.load(mean_path), np.load(std_path)
    np.save(os.path.join(out, "mean.npy"), np.asarray(mean, dtype=np.float64))
    np.save(os.path.join(out, "std.npy"), np.asarray(std, dtype=np.float64))
    names = []
    for name, tensor in checkpoint["autoencoder_state_dict"].items():
        np.save(os.path.join(out, "weight.%s.npy" % name), tensor.detach().cpu().double().numpy())
        names.append(name)
    manifest = {
        "levels": levels,
        "vertex_counts": [len(v) for v in vertices],
        "spiral_lengths": lengths,
        "references": references,
        "filter_sizes_enc": params["filter_sizes_enc"],
        "filter_sizes_dec": params["filter_sizes_dec"],
        "nz": params["nz"],
        "ds_factors": params["ds_factors"],
        "step_sizes": step_sizes,
        "dilation": dilation,
        "weights": names,
        "epoch": checkpoint.get("epoch", -1),
        "checkpoint": checkpoint_path,
    }
    with open(os.path.join(out, "manifest.json"), "w", encoding="utf-8") as handle:
        json.dump(manifest, handle, indent=1)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results")
    parser.add_argument("out")
    parser.add_argument("--reference-vertices", default=None)
    arguments = parser.parse_args(argv)
    references = None
    if arguments.reference_vertices:
        try:
            references = [int(x) for x in arguments.reference_vertices.split(",")]
        except ValueError:
            print("--reference-vertices: expected comma-separated vertex indices, got '%s'" %
                  arguments.reference_vertices, file=sys.stderr)
            return 1
    try:
        convert(arguments.results, arguments.out, references)
    except (ReadError, OSError, KeyError, ValueError, IndexError) as error:
        print(str(error), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
