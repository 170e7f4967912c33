#!/usr/bin/python3
"""`n3dmm import-neural3dmm` on folders from someone else: crafted pickles and checkpoints that try to run a
command must run nothing and be refused naming the file and the class; malformed but harmless files must be
refused in one line naming the file and what was expected (never a traceback or a bare TypeError); and the
reference's layout must be found from the dataset root, a run folder or the checkpoint, with --run among
several runs.

Usage: neural3dmm_untrusted_files_test.py N3DMM_BINARY SOURCE_DIR. Exit status 0 when every check holds.
"""
import copy
import json
import os
import pickle
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import scipy.sparse as sp
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import neural3dmm_import_test as reference  # noqa: E402  (the reference-format folder builder)

failures = []


def check(condition, what):
    print("%s: %s" % ("ok" if condition else "FAIL", what))
    if not condition:
        failures.append(what)


class RunsCommand:
    """Pickles as a call of os.system: what a malicious results folder would ship."""

    def __init__(self, command):
        self.command = command

    def __reduce__(self):
        return os.system, (self.command,)


class EvaluatesCode:
    def __init__(self, code):
        self.code = code

    def __reduce__(self):
        return eval, (self.code,)


class StartsProcess:
    def __init__(self, command):
        self.command = command

    def __reduce__(self):
        return subprocess.Popen, (self.command,)


class Importer:
    def __init__(self, binary, root, network):
        self.binary, self.root, self.network = binary, root, network
        self.references = ",".join(str(r) for r in network["references"])
        self.out = os.path.join(root, "imported.n3dmm")

    def run(self, path=None, extra=(), references=True):
        if os.path.exists(self.out):
            os.remove(self.out)
        command = [self.binary, "import-neural3dmm", path or self.root, "--out", self.out] + list(extra)
        if references:
            command += ["--reference-vertices", self.references]
        return subprocess.run(command, capture_output=True, text=True)


def refused_in_one_line(result, what, *expected):
    """Exit 1, one line on stderr starting with the command's prefix, holding every expected text, no
    traceback, no model file."""
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    text = result.stderr.strip()
    print("   %s -> %s" % (what, text))
    check(result.returncode == 1, "%s: exit status 1 (got %d)" % (what, result.returncode))
    check(len(lines) == 1 and lines[0].startswith("n3dmm import-neural3dmm: "),
          "%s: one line prefixed 'n3dmm import-neural3dmm: ' (got %d lines)" % (what, len(lines)))
    check("Traceback" not in text and "TypeError" not in text, "%s: no traceback or bare TypeError" % what)
    for piece in expected:
        check(piece in text, "%s: the message holds '%s'" % (what, piece))


def write_pickle(path, value, protocol=2):
    with open(path, "wb") as handle:
        pickle.dump(value, handle, protocol=protocol)


def code_execution_is_refused(importer, paths, network):
    marker = os.path.join(importer.root, "pwned")
    touch = "touch " + marker
    matrices_path = paths["matrices"]
    with open(matrices_path, "rb") as handle:
        good_matrices = handle.read()
    with open(paths["checkpoint"], "rb") as handle:
        good_checkpoint = handle.read()
    state = network["model"].state_dict()

    def matrices_with(value):
        matrices = pickle.loads(good_matrices)
        matrices.update(value)
        return matrices

    crafted_pickles = [
        ("a pickle that is os.system itself", RunsCommand(touch), 2, "posix.system"),
        ("os.system in a protocol-0 pickle (Python 2's default)", RunsCommand(touch), 0, "posix.system"),
        ("os.system in a protocol-4 pickle", RunsCommand(touch), 4, "posix.system"),
        ("os.system inside the adjacency list", matrices_with({"A": [RunsCommand(touch)]}), 2, "posix.system"),
        ("builtins.eval of os.system", EvaluatesCode("__import__('os').system('%s')" % touch), 2, "builtins.eval"),
        ("subprocess.Popen", StartsProcess(["touch", marker]), 2, "subprocess.Popen"),
    ]
    for what, value, protocol, name in crafted_pickles:
        write_pickle(matrices_path, value, protocol)
        result = importer.run()
        refused_in_one_line(result, what, matrices_path + ": refuses to load class " + name,
                            "not one of the classes the reference's files hold")
        check(not os.path.exists(marker), "%s: the command did not run (no marker file)" % what)
    with open(matrices_path, "wb") as handle:
        handle.write(good_matrices)

    crafted_checkpoints = [
        ("a checkpoint whose epoch is os.system (legacy torch format)", False),
        ("a checkpoint whose epoch is os.system (zip torch format)", True),
    ]
    for what, zipped in crafted_checkpoints:
        torch.save({"epoch": RunsCommand(touch), "autoencoder_state_dict": state}, paths["checkpoint"],
                   _use_new_zipfile_serialization=zipped)
        result = importer.run()
        refused_in_one_line(result, what, paths["checkpoint"] + ": refuses to load class posix.system",
                            "not one of the classes a PyTorch state dict holds")
        check(not os.path.exists(marker), "%s: the command did not run (no marker file)" % what)
    with open(paths["checkpoint"], "wb") as handle:
        handle.write(good_checkpoint)

    mean_path = os.path.join(paths["data"], "mean.npy")
    good_mean = np.load(mean_path)
    np.save(mean_path, np.array([RunsCommand(touch)], dtype=object), allow_pickle=True)
    result = importer.run()
    refused_in_one_line(result, "a mean.npy holding a pickled object", mean_path + ": expected the per-vertex mean",
                        "plain .npy array")
    check(not os.path.exists(marker), "a mean.npy holding a pickled object: the command did not run")
    np.save(mean_path, good_mean)


def malformed_files_are_named(importer, paths, network):
    with open(paths["matrices"], "rb") as handle:
        good_matrices = handle.read()
    matrices = pickle.loads(good_matrices)

    def replaced(**changes):
        value = dict(matrices)
        value.update(changes)
        return value

    cases = [
        ("a pickle of an int", 5, "expected a dict with keys 'M_verts_faces', 'A', 'D', 'U' and 'F', found int 5"),
        ("'A' an int (was: TypeError: argument of type 'int' is not iterable)", replaced(A=3),
         "'A': expected a list (one entry per level), found int 3"),
        ("a key missing", {k: v for k, v in matrices.items() if k != "U"}, "missing key 'U'"),
        ("a dense D", replaced(D=[np.zeros((2, 2))] + matrices["D"][1:]),
         "'D'[0]: expected a scipy sparse matrix, found an array of shape (2, 2)"),
        ("U of the wrong shape", replaced(U=[sp.csc_matrix((3, 3))] + matrices["U"][1:]),
         "'U'[0]: expected shape"),
        ("faces beyond the vertices", replaced(F=[matrices["F"][0] + 10000] + matrices["F"][1:]),
         "'F'[0]: expected vertex indices in 0.."),
        ("one level too few", replaced(F=matrices["F"][1:]), "expected 5 adjacency, 4 D, U and F entries"),
    ]
    for what, value, expected in cases:
        write_pickle(paths["matrices"], value)
        refused_in_one_line(importer.run(), "matrices: " + what, paths["matrices"] + ": " + expected)
    for what, data, expected in [("an empty file", b"", "expected a pickle, found an empty file"),
                                 ("a truncated pickle", good_matrices[:len(good_matrices) // 2],
                                  "expected a pickle, found a truncated one"),
                                 ("a text file", b"this is not a pickle\n", "expected a pickle of the reference's")]:
        with open(paths["matrices"], "wb") as handle:
            handle.write(data)
        refused_in_one_line(importer.run(), "matrices: " + what, paths["matrices"] + ": " + expected)
    with open(paths["matrices"], "wb") as handle:
        handle.write(good_matrices)

    with open(paths["checkpoint"], "rb") as handle:
        good_checkpoint = handle.read()
    for what, value, expected in [
            ("a list", [1, 2], "expected a dict with 'autoencoder_state_dict'"),
            ("a state dict of ints", {"autoencoder_state_dict": {"conv.0.conv.weight": 3}},
             "'autoencoder_state_dict': expected names mapped to tensors, found str 'conv.0.conv.weight' -> int 3")]:
        torch.save(value, paths["checkpoint"])
        refused_in_one_line(importer.run(), "checkpoint: " + what, paths["checkpoint"] + ": " + expected)
    with open(paths["checkpoint"], "wb") as handle:
        handle.write(b"\x80\x02 random bytes that are no checkpoint")
    refused_in_one_line(importer.run(), "checkpoint: random bytes",
                        paths["checkpoint"] + ": expected a PyTorch checkpoint")
    with open(paths["checkpoint"], "wb") as handle:
        handle.write(good_checkpoint)

    params = copy.deepcopy(network["params"])
    for what, text, expected in [("not JSON", "{'nz': 16", "expected the reference's params as JSON"),
                                 ("nz a string", json.dumps(dict(params, nz="16")),
                                  "'nz': expected a positive integer, found str '16'"),
                                 ("a list", "[1, 2]", "expected a JSON object of the run's args, found list"),
                                 ("step_sizes missing", json.dumps({k: v for k, v in params.items()
                                                                    if k != "step_sizes"}), "missing key 'step_sizes'")]:
        with open(paths["params"], "w") as handle:
            handle.write(text)
        refused_in_one_line(importer.run(), "params: " + what, paths["params"] + ": " + expected)
    with open(paths["params"], "w") as handle:
        json.dump(params, handle)

    mean_path = os.path.join(paths["data"], "mean.npy")
    good_mean = np.load(mean_path)
    np.save(mean_path, good_mean[:-1])
    refused_in_one_line(importer.run(), "mean.npy one vertex short",
                        mean_path + ": expected shape (%d, 3) (the template's vertices), found (%d, 3)" %
                        (len(good_mean), len(good_mean) - 1))
    np.save(mean_path, good_mean)

    with open(paths["template"]) as handle:
        good_template = handle.read()
    with open(paths["template"], "w") as handle:
        handle.write(good_template + "f 1 2 x\n")
    refused_in_one_line(importer.run(), "template with a bad face line",
                        paths["template"] + ": line %d: expected vertex indices after 'f', found 'f 1 2 x'" %
                        (good_template.count("\n") + 1))
    with open(paths["template"], "w") as handle:
        handle.write(good_template)

    refused_in_one_line(importer.run(references=False), "no reference vertices",
                        "give --reference-vertices, one vertex of %s per connected component (it has 2)" %
                        paths["template"])
    refused_in_one_line(importer.run(extra=["--reference-vertices", str(network["references"][0])], references=False),
                        "one reference vertex for two components",
                        "--reference-vertices: expected one vertex in each of the 2 connected components of %s, "
                        "found 1 vertices in 1 of them" % paths["template"])


def the_layout_is_found(importer, paths, network):
    # The reference keeps each run in results/spirals_<model>/latent_<nz>; a second run beside the first.
    second = os.path.join(importer.root, "results", "spirals_autoencoder", "latent_8", "checkpoints")
    shutil.copytree(os.path.dirname(paths["checkpoint"]), second)
    several = importer.run()
    refused_in_one_line(several, "a dataset root with two runs",
                        "holds 2 runs (spirals_autoencoder/latent_16, spirals_autoencoder/latent_8): "
                        "choose one with --run NAME")
    for given, extra, run in [(importer.root, ["--run", "latent_8"], "latent_8"),
                              (importer.root, ["--run", "spirals_autoencoder/latent_16"], "latent_16"),
                              (paths["run"], [], "latent_16"),
                              (paths["checkpoint"], [], "latent_16"),
                              (os.path.join(second, "checkpoint.pth.tar"), [], "latent_8")]:
        what = "import of %s %s" % (os.path.relpath(given, importer.root), " ".join(extra))
        result = importer.run(given, extra)
        print("   %s ->\n%s" % (what, result.stdout + result.stderr))
        check(result.returncode == 0 and os.path.isfile(importer.out), "%s: exit 0 and a model file" % what)
        check("run spirals_autoencoder/%s (dataset root %s)" % (run, importer.root) in result.stdout,
              "%s: says which run and root it read" % what)
        for key, path in (("checkpoint", os.path.join(os.path.dirname(paths["run"]), run, "checkpoints",
                                                       "checkpoint.pth.tar")),
                          ("template", paths["template"]), ("matrices", paths["matrices"]),
                          ("mean", os.path.join(paths["data"], "mean.npy"))):
            check("read %-10s %s\n" % (key, path) in result.stdout, "%s: says it read %s from %s" % (what, key, path))
    refused_in_one_line(importer.run(extra=["--run", "latent_32"]), "--run of a run that is not there",
                        "no run 'latent_32' (the runs are spirals_autoencoder/latent_16, spirals_autoencoder/latent_8)")
    shutil.rmtree(os.path.dirname(second))


def a_python_without_the_packages_is_named(importer):
    """--python pointing at a Python that lacks numpy and torch (Debian's, without its site packages), or at
    nothing: one line saying what to install."""
    bare = os.path.join(importer.root, "python-without-packages")
    with open(bare, "w") as handle:
        handle.write("#!/bin/sh\nexec /usr/bin/python3 -S \"$@\"\n")
    os.chmod(bare, 0o755)
    refused_in_one_line(importer.run(extra=["--python", bare]), "a Python without numpy or torch",
                        "ModuleNotFoundError: No module named 'numpy' (install Debian's python3-torch, "
                        "python3-numpy and python3-scipy, or give --python)")
    missing = os.path.join(importer.root, "no-such-python")
    refused_in_one_line(importer.run(extra=["--python", missing]), "a --python that does not exist",
                        "cannot run %s (No such file or directory): install Debian's python3-torch" % missing)


def known_templates_get_the_notebooks_reference_points(source):
    """A COMA-sized template (5,023 vertices in 3 components) without reference points: the message gives
    the notebook's 3567,4051,4597; DFAUST's 6,890 vertices in one piece: 414."""
    sys.path.insert(0, os.path.join(source, "tools", "neural3dmm"))
    import neural3dmm_reader as reader

    def chains(sizes):
        rows, cols, start = [], [], 0
        for size in sizes:
            for v in range(start, start + size - 1):
                rows += [v, v + 1]
                cols += [v + 1, v]
            start += size
        return sp.csc_matrix((np.ones(len(rows)), (rows, cols)), shape=(start, start))

    for sizes, expected in (([5023 - 2 * 370, 370, 370], "as COMA's; the reference notebook uses --reference-vertices "
                                                         "3567,4051,4597"),
                            ([6890], "as DFAUST's; the reference notebook uses --reference-vertices 414")):
        try:
            reader.check_reference_vertices(None, "template.obj", "_params.json", chains(sizes))
            message = ""
        except reader.ReadError as error:
            message = str(error)
        print("   %d vertices in %d components -> %s" % (sum(sizes), len(sizes), message))
        check(expected in message, "%d-vertex template: the message suggests the notebook's points" % sum(sizes))


def main(binary, source):
    network = reference.reference_network(source)
    with tempfile.TemporaryDirectory(prefix="n3dmm-untrusted-") as root:
        paths = reference.write_reference_folder(root, network)
        importer = Importer(binary, root, network)
        first = importer.run()
        check(first.returncode == 0, "the untouched folder imports (%s)" % first.stderr.strip())
        code_execution_is_refused(importer, paths, network)
        malformed_files_are_named(importer, paths, network)
        the_layout_is_found(importer, paths, network)
        a_python_without_the_packages_is_named(importer)
        last = importer.run()
        check(last.returncode == 0, "the restored folder imports again (%s)" % last.stderr.strip())
    known_templates_get_the_notebooks_reference_points(source)
    print("FAIL: %d checks" % len(failures) if failures else "PASS")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
