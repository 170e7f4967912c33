#pragma once
// A fixture of LayerCheck.*: ui may include model/, not the executables.
#include "app/cli/command.h"
#include "model/nn/layer.h"
