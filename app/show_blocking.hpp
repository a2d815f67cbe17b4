// dst show RUN.h5 --blocking (show_blocking.cpp).
#pragma once

#include <string>

namespace dst::app {

// Prints the blocking curve of each summary estimate over the averaged samples,
// with whether it converged and, where not, how many samples a plateau would need.
int ShowBlockingCommand(const std::string& path, bool json);

}  // namespace dst::app
