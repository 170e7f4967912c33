#pragma once
// What the file browser was opened for. The explorer UI acts on its result by this, never by its title; a
// part's panel asks for a dialog by naming one.
#include <string>

#include "ui/file_browser.h"

namespace n3dmm {

enum class BrowsePurpose { OpenModel, OpenDataset, TrainingData, SaveScreenshot, ExportMesh, ExportWalk, Turntable };

// Opens browser for purpose (its mode, title, file types and suggested name follow from it) in folder.
void openFileBrowser(FileBrowser& browser, BrowsePurpose purpose, const std::string& folder);

}  // namespace n3dmm
