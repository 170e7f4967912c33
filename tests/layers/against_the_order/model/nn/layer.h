#pragma once
// A fixture of LayerCheck.*: nn may include core, but never ImGui.
#include <imgui.h>

#include "model/core/clock.h"
