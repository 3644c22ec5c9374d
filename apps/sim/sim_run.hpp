#pragma once
#include <string>

#include "sim_args.hpp"

namespace mapfix::sim_app {

// Renders the sequence and writes every output file; false with a message on the first failure.
bool runSimulation(const SimOptions& options, std::string* error);

}  // namespace mapfix::sim_app
