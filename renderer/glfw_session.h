#pragma once
// GLFW's process-wide initialisation, shared by every context and window the renderer creates.
#include <string>

namespace n3dmm {

// Initialises GLFW on first use and keeps it until the process exits. Terminating it whenever the last
// window closed would drop the display connection, and an X server that resets when its last client
// leaves (Xvfb's default) then refuses the next connection for a moment. Throws std::runtime_error
// saying why when there is no display. Call from the main thread, as GLFW requires.
void initialiseGlfw();

// The last error GLFW reported since the previous call, or a placeholder; for exception messages.
std::string takeGlfwError();

}  // namespace n3dmm
