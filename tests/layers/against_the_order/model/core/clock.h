#pragma once
// A fixture of LayerCheck.*: core reaches up into training.
#include "model/training/trainer.h"
