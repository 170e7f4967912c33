#!/usr/bin/python3
"""Reads a training run of the reference Neural3DMM PyTorch code (gbouritsas/Neural3DMM) and writes what a
converted model needs as plain .npy arrays plus manifest.json, for `n3dmm import-neural3dmm`.

The reference keeps its spirals out of the checkpoint and recomputes them from the template and the
hierarchy's matrices at every start, so this reader recomputes them by the reference's rules: its start
vertex (Dijkstra predecessor toward the reference point, float64 edge lengths, ties to the smaller
predecessor), its ring walks (counter-clockwise in the face winding; at a boundary the walk returns to
the start and continues the other way after one -1), its dilation over the padded list, and its length
int(mean + 2 std). Index -1 is the dummy vertex; converted, it becomes the level's vertex count.

The files come from other people's machines, so nothing in them may run code: the matrices' pickle goes
through an unpickler that admits only the classes the reference writes there, the checkpoint through
torch's weights-only loader, the arrays through np.load without pickles. Any file that is not what the
reference writes is refused with one line naming the file and what was expected.

Usage: neural3dmm_reader.py PATH OUT_DIR [--run NAME] [--reference-vertices I,J,...]
PATH is the dataset root, a run folder (results/<model>/latent_<d>) or a checkpoint file.
Needs Debian's python3-torch, python3-numpy and python3-scipy. Exits 1 with one line on stderr on failure.

Sections: [untrusted files] restricted loading and checks; [layout] where the reference keeps each file;
[spirals] the reference's spirals; [conversion] the arrays n3dmm reads; [main].
"""
import _compat_pickle
import argparse
import collections
import copyreg
import codecs
import heapq
import json
import math
import os
import pickle
import re
import sys

import numpy as np


class ReadError(Exception):
    pass


# ----------------------------------------------------------------------------------------------------
# [untrusted files] Restricted loading and checks.

def _allowed_pickle_globals():
    """(module, name) -> object for every global a downsampling_matrices.pkl of the reference holds:
    {'M_verts_faces': [(v, f) arrays], 'A', 'D', 'U': scipy.sparse matrices, 'F': face arrays}, written by
    Python 2 or 3, any protocol, numpy 1 or 2 (numpy._core), scipy before or after its private modules."""
    import scipy.sparse

    allowed = {
        ("collections", "OrderedDict"): collections.OrderedDict,
        # protocols 0 and 1 rebuild plain objects (the sparse matrices) through copyreg
        ("copyreg", "_reconstructor"): copyreg._reconstructor,
        ("builtins", "object"): object,
        ("builtins", "bytes"): bytes,  # an empty array's data under protocol 2: bytes()
        # protocol 2 and below write bytes (an array's data) as _codecs.encode(text, 'latin1')
        ("_codecs", "encode"): codecs.encode,
        ("numpy", "ndarray"): np.ndarray,
        ("numpy", "dtype"): np.dtype,
    }
    for core in ("numpy.core", "numpy._core"):
        allowed[(core + ".multiarray", "_reconstruct")] = np.core.multiarray._reconstruct
        allowed[(core + ".multiarray", "scalar")] = np.core.multiarray.scalar
        allowed[(core + ".numeric", "_frombuffer")] = np.core.numeric._frombuffer
    for kind in ("csc", "csr", "coo"):
        matrix = getattr(scipy.sparse, kind + "_matrix")
        for module in ("scipy.sparse", "scipy.sparse." + kind, "scipy.sparse._" + kind):
            allowed[(module, kind + "_matrix")] = matrix
    return allowed


class ReferencePickleUnpickler(pickle.Unpickler):
    """Admits only the globals of _allowed_pickle_globals(); any other (os.system, subprocess.Popen,
    builtins.eval, ...) is refused before it is looked up, so a crafted pickle cannot run code."""

    allowed = None

    def __init__(self, handle, path):
        super().__init__(handle, encoding="latin1")  # Python 2 pickles: numpy's data is latin-1 text
        self.path = path
        if ReferencePickleUnpickler.allowed is None:
            ReferencePickleUnpickler.allowed = _allowed_pickle_globals()

    def find_class(self, module, name):
        # Python 2 names (copy_reg, __builtin__) as Python 3 knows them, as the default find_class maps them
        key = _compat_pickle.NAME_MAPPING.get((module, name),
                                              (_compat_pickle.IMPORT_MAPPING.get(module, module), name))
        found = self.allowed.get(key)
        if found is None:
            raise ReadError("%s: refuses to load class %s.%s: not one of the classes the reference's files hold "
                            "(numpy arrays and dtypes, scipy sparse matrices, OrderedDict)" % (self.path, key[0], key[1]))
        return found

    def persistent_load(self, pid):
        raise ReadError("%s: holds a persistent reference, which the reference's pickles never do" % self.path)


def load_reference_pickle(path):
    try:
        with open(path, "rb") as handle:
            return ReferencePickleUnpickler(handle, path).load()
    except ReadError:
        raise
    except OSError as error:
        raise ReadError("%s: cannot be read (%s)" % (path, error.strerror or error))
    except EOFError:
        raise ReadError("%s: expected a pickle, found %s" %
                        (path, "an empty file" if os.path.getsize(path) == 0 else "a truncated one"))
    except pickle.UnpicklingError as error:
        if "truncated" in str(error):
            raise ReadError("%s: expected a pickle, found a truncated one (%s)" % (path, error))
        raise ReadError("%s: expected a pickle of the reference's matrices, found a damaged or foreign file (%s)" %
                        (path, error))
    except Exception as error:  # pickle reports damage as UnpicklingError, ValueError, TypeError, ...
        raise ReadError("%s: expected a pickle of the reference's matrices, found a damaged or foreign file (%s: %s)" %
                        (path, type(error).__name__, error))


def load_checkpoint(path):
    """torch.load restricted to tensors, storages and OrderedDict (torch's weights-only unpickler)."""
    import torch

    try:
        checkpoint = torch.load(path, map_location="cpu", weights_only=True)
    except OSError as error:
        raise ReadError("%s: cannot be read (%s)" % (path, error.strerror or error))
    except Exception as error:  # torch reports format problems in many exception types
        text = str(error)
        refused = re.search(r"[Uu]nsupported class (\S+)", text)
        if refused:
            raise ReadError("%s: refuses to load class %s: not one of the classes a PyTorch state dict holds "
                            "(tensors, storages, OrderedDict)" % (path, refused.group(1)))
        text = text.split("WeightsUnpickler error: ")[-1]
        raise ReadError("%s: expected a PyTorch checkpoint (torch.save of the reference's dict), found a damaged, "
                        "foreign or code-carrying file (%s: %s)" % (path, type(error).__name__, text.strip()))
    if not isinstance(checkpoint, dict) or not isinstance(checkpoint.get("autoencoder_state_dict"), dict):
        raise ReadError("%s: expected a dict with 'autoencoder_state_dict' (a dict of tensors), found %s" %
                        (path, describe(checkpoint if not isinstance(checkpoint, dict)
                                        else checkpoint.get("autoencoder_state_dict"))))
    for name, tensor in checkpoint["autoencoder_state_dict"].items():
        if not isinstance(name, str) or not isinstance(tensor, torch.Tensor):
            raise ReadError("%s: 'autoencoder_state_dict': expected names mapped to tensors, found %s -> %s" %
                            (path, describe(name), describe(tensor)))
    epoch = checkpoint.get("epoch", -1)
    if not isinstance(epoch, int) or isinstance(epoch, bool):
        raise ReadError("%s: 'epoch': expected an integer, found %s" % (path, describe(epoch)))
    return checkpoint


def load_array(path, what):
    try:
        array = np.load(path, allow_pickle=False)  # an .npy never needs pickles; a pickled one could run code
    except OSError as error:
        raise ReadError("%s: cannot be read (%s)" % (path, error.strerror or error))
    except ValueError as error:
        raise ReadError("%s: expected %s as a plain .npy array, found %s" % (path, what, error))
    if not isinstance(array, np.ndarray) or array.dtype.kind not in "fiu":
        raise ReadError("%s: expected %s as a numeric .npy array, found %s" % (path, what, describe(array)))
    return array


def load_params(path):
    try:
        with open(path, "r", encoding="utf-8") as handle:
            params = json.load(handle)
    except OSError as error:
        raise ReadError("%s: cannot be read (%s)" % (path, error.strerror or error))
    except ValueError as error:  # also UnicodeDecodeError
        raise ReadError("%s: expected the reference's params as JSON, found %s" % (path, error))
    if not isinstance(params, dict):
        raise ReadError("%s: expected a JSON object of the run's args, found %s" % (path, describe(params)))
    for key in ("filter_sizes_enc", "filter_sizes_dec", "nz", "ds_factors", "step_sizes"):
        if key not in params:
            raise ReadError("%s: missing key '%s'" % (path, key))
    if not is_whole(params["nz"]) or params["nz"] < 1:
        raise ReadError("%s: 'nz': expected a positive integer, found %s" % (path, describe(params["nz"])))
    for key in ("ds_factors", "step_sizes") + (("dilation",) if params.get("dilation") is not None else ()):
        if not isinstance(params[key], list) or not all(is_whole(v) and v >= 1 for v in params[key]):
            raise ReadError("%s: '%s': expected a list of positive integers, found %s" % (path, key, describe(params[key])))
    for key in ("filter_sizes_enc", "filter_sizes_dec"):
        value = params[key]
        if not (isinstance(value, list) and len(value) == 2 and isinstance(value[0], list) and
                isinstance(value[1], list) and all(is_whole(v) and v >= 1 for v in value[0]) and
                all(v is None or is_whole(v) or (isinstance(v, list) and all(is_whole(w) for w in v))
                    for v in value[1])):
            raise ReadError("%s: '%s': expected [[channels per level], [extra convolution per level]] of integers, "
                            "found %s" % (path, key, describe(value)))
    return params


def is_whole(value):
    return isinstance(value, int) and not isinstance(value, bool)


def describe(value):
    """A short description of what was found, for messages."""
    if isinstance(value, np.ndarray):
        return "an array of shape %s and dtype %s" % (tuple(value.shape), value.dtype)
    text = repr(value)
    return "%s %s" % (type(value).__name__, text if len(text) <= 60 else text[:57] + "...")


def check_matrices(path, matrices):
    """The reference's pickle: {'M_verts_faces': [(vertices (V, 3), faces (F, 3))] finest first, 'A': [V x V
    adjacency per level], 'D': [coarse x fine], 'U': [fine x coarse], 'F': [faces of levels 1...]}."""
    import scipy.sparse

    if not isinstance(matrices, dict):
        raise ReadError("%s: expected a dict with keys 'M_verts_faces', 'A', 'D', 'U' and 'F', found %s" %
                        (path, describe(matrices)))
    for key in ("M_verts_faces", "A", "D", "U", "F"):
        if key not in matrices:
            raise ReadError("%s: missing key '%s'" % (path, key))
        if not isinstance(matrices[key], (list, tuple)):
            raise ReadError("%s: '%s': expected a list (one entry per level), found %s" %
                            (path, key, describe(matrices[key])))
    levels = len(matrices["M_verts_faces"])
    if levels < 2 or len(matrices["A"]) != levels or any(len(matrices[k]) != levels - 1 for k in "DUF"):
        raise ReadError("%s: expected %d adjacency, %d D, U and F entries for %d levels, found %d, %d, %d and %d" %
                        (path, levels, levels - 1, levels, len(matrices["A"]), len(matrices["D"]),
                         len(matrices["U"]), len(matrices["F"])))
    counts = []
    for level, pair in enumerate(matrices["M_verts_faces"]):
        where = "%s: 'M_verts_faces'[%d]" % (path, level)
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise ReadError("%s: expected a (vertices, faces) pair, found %s" % (where, describe(pair)))
        vertices, faces = pair
        if not isinstance(vertices, np.ndarray) or vertices.ndim != 2 or vertices.shape[1] != 3 or \
                vertices.dtype.kind != "f" or not np.all(np.isfinite(vertices)):
            raise ReadError("%s: expected finite vertices of shape (V, 3), found %s" % (where, describe(vertices)))
        check_faces(where + " faces", faces, len(vertices))
        counts.append(len(vertices))
    for level, faces in enumerate(matrices["F"]):
        check_faces("%s: 'F'[%d]" % (path, level), faces, counts[level + 1])
    for key, shape_of in (("A", lambda l: (counts[l], counts[l])), ("D", lambda l: (counts[l + 1], counts[l])),
                          ("U", lambda l: (counts[l], counts[l + 1]))):
        for level, matrix in enumerate(matrices[key]):
            if not scipy.sparse.issparse(matrix):
                raise ReadError("%s: '%s'[%d]: expected a scipy sparse matrix, found %s" %
                                (path, key, level, describe(matrix)))
            try:
                shape, data = matrix.shape, matrix.tocoo().data
            except Exception as error:  # a matrix object whose fields were tampered with
                raise ReadError("%s: '%s'[%d]: a damaged sparse matrix (%s: %s)" %
                                (path, key, level, type(error).__name__, error))
            if tuple(shape) != shape_of(level):
                raise ReadError("%s: '%s'[%d]: expected shape %s (the levels have %s vertices), found %s" %
                                (path, key, level, shape_of(level), counts, tuple(shape)))
            if not np.all(np.isfinite(data)):
                raise ReadError("%s: '%s'[%d]: expected finite values" % (path, key, level))
    return levels


def check_faces(where, faces, vertex_count):
    if not isinstance(faces, np.ndarray) or faces.ndim != 2 or faces.shape[1] != 3 or faces.dtype.kind not in "iu":
        raise ReadError("%s: expected integer triangles of shape (F, 3), found %s" % (where, describe(faces)))
    if faces.size and (faces.min() < 0 or faces.max() >= vertex_count):
        raise ReadError("%s: expected vertex indices in 0..%d, found %d" %
                        (where, vertex_count - 1, faces.min() if faces.min() < 0 else faces.max()))


def read_obj_triangles(path, vertex_count):
    """The template's triangles, 0-based; its vertex count must be the matrices' finest level's."""
    triangles = []
    vertices_so_far = 0
    try:
        with open(path, "r", encoding="utf-8", errors="replace") as obj:
            for number, line in enumerate(obj, 1):
                words = line.split()
                if words and words[0] == "v":
                    vertices_so_far += 1
                if not words or words[0] != "f":
                    continue
                try:
                    corners = [int(word.split("/")[0]) for word in words[1:]]
                except ValueError:
                    raise ReadError("%s: line %d: expected vertex indices after 'f', found '%s'" %
                                    (path, number, line.strip()))
                if len(corners) != 3:
                    raise ReadError("%s: line %d: expected a triangle, got %d corners" % (path, number, len(corners)))
                corners = [c - 1 if c > 0 else vertices_so_far + c for c in corners]  # negative: relative
                if any(not 0 <= c < vertex_count for c in corners):
                    raise ReadError("%s: line %d: expected vertex indices in 1..%d (the matrices' finest level), "
                                    "found '%s'" % (path, number, vertex_count, line.strip()))
                triangles.append(tuple(corners))
    except OSError as error:
        raise ReadError("%s: cannot be read (%s)" % (path, error.strerror or error))
    if vertices_so_far != vertex_count:
        raise ReadError("%s: expected %d vertices (the finest level of the matrices), found %d" %
                        (path, vertex_count, vertices_so_far))
    if not triangles:
        raise ReadError("%s: expected the template's triangles ('f' lines), found none" % path)
    return triangles


# ----------------------------------------------------------------------------------------------------
# [layout] Where the reference keeps each file (its notebook, with root_dir/DATASET as ROOT and the run's
# args['name'] as NAME, often ''):
#   ROOT/template/template.obj
#   ROOT/template/COMA_downsample/downsampling_matrices.pkl    (or meshlab_downsample)
#   ROOT/preprocessed/NAME/mean.npy, std.npy, train.npy, test.npy
#   ROOT/results/spirals_<model>/latent_<nz>/checkpoints/NAME/checkpoint.pth.tar   (checkpoint<epoch>.pth.tar too)
#   ROOT/results/spirals_<model>/latent_<nz>/checkpoints/NAME_params.json
# A folder that keeps the files elsewhere still works: each file not where the layout puts it is the
# shallowest of that name under ROOT.

CHECKPOINT_NAME = "checkpoint.pth.tar"


def checkpoints_under(folder):
    found = []
    for parent, folders, files in os.walk(folder):
        folders.sort()
        if CHECKPOINT_NAME in files:
            found.append(os.path.join(parent, CHECKPOINT_NAME))
    return found


def path_parts(path):
    return os.path.normpath(os.path.abspath(path)).split(os.sep)


def run_name(checkpoint):
    """The run as the reference's layout names it: the folders after results/ without 'checkpoints',
    e.g. spirals_autoencoder/latent_16 (with its NAME folder when args['name'] was set)."""
    parts = path_parts(os.path.dirname(checkpoint))
    if "results" in parts:
        parts = parts[len(parts) - parts[::-1].index("results"):]
    else:
        parts = parts[-3:]
    return "/".join(part for part in parts if part != "checkpoints") or os.path.basename(os.path.dirname(checkpoint))


def choose_run(folder, checkpoints, wanted):
    names = [run_name(c) for c in checkpoints]
    if wanted is None:
        if len(checkpoints) == 1:
            return checkpoints[0]
        raise ReadError("%s: holds %d runs (%s): choose one with --run NAME" % (folder, len(names), ", ".join(names)))
    wanted = wanted.strip("/")
    matches = [c for c, n in zip(checkpoints, names) if n == wanted or n.endswith("/" + wanted)]
    if len(matches) == 1:
        return matches[0]
    raise ReadError("%s: %s run '%s' (the runs are %s)" %
                    (folder, "no" if not matches else "more than one", wanted, ", ".join(names)))


def shallowest(root, name, suffix=False):
    best = None
    for parent, folders, files in os.walk(root):
        folders.sort()
        for entry in sorted(files):
            if entry == name or (suffix and entry.endswith(name)):
                path = os.path.join(parent, entry)
                if best is None or path.count(os.sep) < best.count(os.sep):
                    best = path
    return best


def first_file(candidates):
    for candidate in candidates:
        if candidate and os.path.isfile(candidate):
            return candidate
    return None


def dataset_root(checkpoint, checkpoints_folder):
    """ROOT: above results/ in the reference's layout, else the nearest folder above the checkpoint that holds
    template/template.obj or template.obj."""
    if checkpoints_folder is not None:
        run = os.path.dirname(checkpoints_folder)
        results = os.path.dirname(os.path.dirname(run))
        if os.path.basename(results) == "results":
            return os.path.dirname(results)
    folder = os.path.dirname(os.path.abspath(checkpoint))
    while True:
        if first_file([os.path.join(folder, "template", "template.obj"), os.path.join(folder, "template.obj")]):
            return folder
        parent = os.path.dirname(folder)
        if parent == folder:
            raise ReadError("%s: no template.obj found: the reference keeps it in ROOT/template/ with the run in "
                            "ROOT/results/spirals_<model>/latent_<nz>/checkpoints/" % checkpoint)
        folder = parent


def locate_run(given, wanted_run):
    """Every file of one run: given is the dataset root, a run folder or a checkpoint file."""
    if os.path.isdir(given):
        checkpoints = checkpoints_under(given)
        if not checkpoints:
            raise ReadError("%s: no %s found (the reference writes it to results/spirals_<model>/latent_<nz>/"
                            "checkpoints/)" % (given, CHECKPOINT_NAME))
        checkpoint = choose_run(given, checkpoints, wanted_run)
    elif os.path.isfile(given):
        if wanted_run is not None:
            raise ReadError("--run %s: a checkpoint file names its run already (%s)" % (wanted_run, given))
        checkpoint = given
    else:
        raise ReadError("%s: no such file or folder" % given)

    folder = os.path.dirname(os.path.abspath(checkpoint))
    checkpoints_folder, name = None, ""
    if os.path.basename(folder) == "checkpoints":
        checkpoints_folder = folder
    elif os.path.basename(os.path.dirname(folder)) == "checkpoints":
        checkpoints_folder, name = os.path.dirname(folder), os.path.basename(folder)
    root = dataset_root(checkpoint, checkpoints_folder)

    files = {"checkpoint": checkpoint}
    beside = sorted(entry for entry in os.listdir(folder) if entry.endswith("_params.json"))
    files["params"] = first_file([os.path.join(checkpoints_folder, name + "_params.json") if checkpoints_folder
                                  else None] + ([os.path.join(folder, beside[0])] if len(beside) == 1 else []))
    if files["params"] is None:
        raise ReadError("%s: no %s_params.json beside it (the reference writes the run's args there)%s" %
                        (checkpoint, name, ": several are, %s" % ", ".join(beside) if len(beside) > 1 else ""))
    params = load_params(files["params"])
    name = params.get("name") if isinstance(params.get("name"), str) else name

    downsampling = params.get("downsample_directory")
    downsampling = os.path.basename(os.path.normpath(downsampling)) if isinstance(downsampling, str) else None
    template = os.path.join(root, "template")
    files["template"] = first_file([os.path.join(template, "template.obj"), os.path.join(root, "template.obj")]) \
        or shallowest(root, "template.obj")
    files["matrices"] = first_file([os.path.join(template, folder_name, "downsampling_matrices.pkl")
                                    for folder_name in (downsampling, "COMA_downsample", "meshlab_downsample")
                                    if folder_name]) or shallowest(root, "downsampling_matrices.pkl")
    preprocessed = os.path.join(root, "preprocessed")
    for key in ("mean", "std"):
        files[key] = first_file([os.path.join(preprocessed, name, key + ".npy") if name else None,
                                 os.path.join(preprocessed, key + ".npy")]) or shallowest(root, key + ".npy")
    for key, what in (("template", "template.obj"), ("matrices", "downsampling_matrices.pkl"),
                      ("mean", "mean.npy"), ("std", "std.npy")):
        if files[key] is None:
            raise ReadError("%s: no %s found (the reference keeps it in %s)" %
                            (root, what, {"template": "ROOT/template/", "matrices": "ROOT/template/COMA_downsample/",
                                          "mean": "ROOT/preprocessed/NAME/", "std": "ROOT/preprocessed/NAME/"}[key]))
    return root, run_name(checkpoint), params, files


# ----------------------------------------------------------------------------------------------------
# [spirals] The reference's spirals, by its rules.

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
# [conversion] The arrays n3dmm reads.

# Templates whose reference points the reference's notebook gives: (vertices, components) -> points.
KNOWN_REFERENCE_POINTS = {(5023, 3): ("COMA", [3567, 4051, 4597]), (6890, 1): ("DFAUST", [414])}


def component_labels(adjacency):
    import scipy.sparse.csgraph

    count, labels = scipy.sparse.csgraph.connected_components(adjacency, directed=False)
    return count, labels


def check_reference_vertices(reference_vertices, template_path, params_path, adjacency):
    """One reference vertex per connected component of the template, as the reference needs."""
    count, labels = component_labels(adjacency)
    vertex_count = adjacency.shape[0]
    known = KNOWN_REFERENCE_POINTS.get((vertex_count, count))
    hint = (" (a template of %d vertices in %d component%s, as %s's; the reference notebook uses "
            "--reference-vertices %s for it)" % (vertex_count, count, "s" if count > 1 else "", known[0],
                                                  ",".join(str(v) for v in known[1]))) if known else ""
    if not reference_vertices:
        raise ReadError("%s: the reference points are not recorded (the reference code sets them in its notebook): "
                        "give --reference-vertices, one vertex of %s per connected component (it has %d)%s" %
                        (params_path, template_path, count, hint))
    for r in reference_vertices:
        if not 0 <= r < vertex_count:
            raise ReadError("--reference-vertices: vertex %d is outside 0..%d (%s)" % (r, vertex_count - 1, template_path))
    components = [int(labels[r]) for r in reference_vertices]
    if len(reference_vertices) != count or len(set(components)) != count:
        raise ReadError("--reference-vertices: expected one vertex in each of the %d connected components of %s, "
                        "found %d vertices in %d of them%s" %
                        (count, template_path, len(reference_vertices), len(set(components)), hint))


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


def convert(given, out, reference_vertices, wanted_run):
    root, run, params, files = locate_run(given, wanted_run)
    checkpoint = load_checkpoint(files["checkpoint"])
    matrices = load_reference_pickle(files["matrices"])
    levels = check_matrices(files["matrices"], matrices)
    step_sizes = list(params["step_sizes"])
    dilation = list(params.get("dilation") or [1] * levels)
    if len(step_sizes) != levels or len(dilation) != levels:
        raise ReadError("%s: step_sizes and dilation need %d values (one per level of %s)" %
                        (files["params"], levels, files["matrices"]))

    vertices = [np.asarray(v, dtype=np.float64) for v, _ in matrices["M_verts_faces"]]
    triangles = [read_obj_triangles(files["template"], len(vertices[0]))] + \
        [[tuple(int(x) for x in f) for f in faces] for faces in matrices["F"]]
    neighbours = [adjacency_lists(a) for a in matrices["A"]]
    if reference_vertices is None:
        recorded = params.get("reference_points")
        reference_vertices = recorded[0] if isinstance(recorded, list) and recorded and \
            isinstance(recorded[0], list) and all(is_whole(r) for r in recorded[0]) else None
    check_reference_vertices(reference_vertices, files["template"], files["params"], matrices["A"][0])
    references = [list(reference_vertices)]
    for level in range(1, levels):
        references.append([int(np.argmin(np.sum(np.square(vertices[level] - vertices[0][r]), axis=1)))
                           for r in reference_vertices])
    mean = load_array(files["mean"], "the per-vertex mean of shape (%d, 3)" % len(vertices[0]))
    std = load_array(files["std"], "the per-vertex standard deviation of shape (%d, 3)" % len(vertices[0]))
    for key, array in (("mean", mean), ("std", std)):
        if array.shape != (len(vertices[0]), 3):
            raise ReadError("%s: expected shape (%d, 3) (the template's vertices), found %s" %
                            (files[key], len(vertices[0]), tuple(array.shape)))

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
        "checkpoint": files["checkpoint"],
        "params_file": files["params"],
        "run": run,
        "root": root,
        "sources": [[key, os.path.abspath(files[key])] for key in ("checkpoint", "params", "template", "matrices",
                                                                   "mean", "std")],
    }
    with open(os.path.join(out, "manifest.json"), "w", encoding="utf-8") as handle:
        json.dump(manifest, handle, indent=1)


# ----------------------------------------------------------------------------------------------------
# [main]

class OneLineArgumentParser(argparse.ArgumentParser):
    def error(self, message):
        raise ReadError("neural3dmm_reader: %s" % message)


def main(argv):
    parser = OneLineArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results")
    parser.add_argument("out")
    parser.add_argument("--run", default=None)
    parser.add_argument("--reference-vertices", default=None)
    try:
        arguments = parser.parse_args(argv)
        references = None
        if arguments.reference_vertices:
            try:
                references = [int(x) for x in arguments.reference_vertices.split(",")]
            except ValueError:
                raise ReadError("--reference-vertices: expected comma-separated vertex indices, got '%s'" %
                                arguments.reference_vertices)
        convert(arguments.results, arguments.out, references, arguments.run)
    except ReadError as error:
        print(str(error), file=sys.stderr)
        return 1
    except MemoryError:
        print("%s: a file of the run declares more data than fits in memory" % (argv[0] if argv else "the run"),
              file=sys.stderr)
        return 1
    except Exception as error:  # never a traceback: one line saying what failed where
        print("%s: the reader failed unexpectedly (%s: %s); please report it with the folder's listing" %
              (argv[0] if argv else "neural3dmm_reader", type(error).__name__, error), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
