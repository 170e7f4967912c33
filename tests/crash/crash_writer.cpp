// n3dmm_crash_writer: the victim of the crash-safety test. Loads a model, prepares two versions (A and B)
// of a checkpoint and of a mesh export, and then writes them in turn forever with the library's own
// save functions, until it is killed:
//   n3dmm_crash_writer MODEL CHECKPOINT_OUT EXPORT_OUT           writes A, B, A, ... ; "ready" once set up,
//       then at every stage of every atomic write one line "<stage> <file>" (created, complete, replaced),
//       after which it waits for one byte on stdin: the test kills it at a stage of its choosing.
//   n3dmm_crash_writer MODEL CHECKPOINT_OUT EXPORT_OUT --once V  writes version V (a or b) once and exits
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "model/core/atomic_file.h"
#include "model/io/export_mesh.h"
#include "model/format/checkpoint.h"
#include "model/inference/morphable_model.h"

namespace {

struct Version {
  n3dmm::Checkpoint checkpoint;
  n3dmm::ExportMesh mesh;
};

Version makeVersion(const n3dmm::Checkpoint& base, n3dmm::MorphableModel& model, const std::string& name,
                    float latentValue) {
  Version version;
  version.checkpoint = base;
  version.checkpoint.metadata.emplace_back("crash_test_version", name);
  const std::vector<float> code(static_cast<size_t>(model.latentSize()), latentValue);
  version.mesh = n3dmm::makeExportMesh(model.decode(code.data(), 1), base.templateMesh.triangles);
  return version;
}

// Announces the stage and waits for the test's go-ahead; a closed stdin ends the writer.
void waitAtStage(const std::filesystem::path& path, n3dmm::AtomicWriteStage stage) {
  const char* name = stage == n3dmm::AtomicWriteStage::TemporaryCreated    ? "created"
                     : stage == n3dmm::AtomicWriteStage::TemporaryComplete ? "complete"
                                                                           : "replaced";
  std::printf("%s %s\n", name, path.filename().c_str());
  std::fflush(stdout);
  char go = 0;
  if (::read(STDIN_FILENO, &go, 1) != 1) std::_Exit(3);
}

void write(const Version& version, const char* checkpointPath, const char* exportPath) {
  n3dmm::saveCheckpoint(checkpointPath, version.checkpoint);
  n3dmm::ExportInfo info;
  info.name = "crash test";
  n3dmm::exportMesh(exportPath, version.mesh, info);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 && !(argc == 6 && std::strcmp(argv[4], "--once") == 0)) {
    std::fprintf(stderr, "usage: n3dmm_crash_writer MODEL CHECKPOINT_OUT EXPORT_OUT [--once a|b]\n");
    return 2;
  }
  try {
    const n3dmm::Checkpoint base = n3dmm::loadCheckpoint(argv[1]);
    n3dmm::MorphableModel model(base);
    const Version a = makeVersion(base, model, "a", 0.0f), b = makeVersion(base, model, "b", 1.5f);
    if (argc == 6) {
      write(std::strcmp(argv[5], "b") == 0 ? b : a, argv[2], argv[3]);
      return 0;
    }
    n3dmm::setAtomicWriteObserver(waitAtStage);
    std::printf("ready\n");
    std::fflush(stdout);
    for (unsigned long i = 0;; ++i) write(i % 2 == 0 ? a : b, argv[2], argv[3]);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "n3dmm_crash_writer: %s\n", error.what());
    return 1;
  }
}
