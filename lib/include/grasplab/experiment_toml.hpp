// Experiment descriptors: TOML files (data only, no scripting) parsed into an ExperimentSpec.
// The schema is documented in experiments/README.md. Every problem in a file is collected and
// reported at once as "FILE:LINE:COLUMN: key: message" (unknown keys with a "did you mean").
#pragma once

#include <string>

#include "grasplab/experiment.hpp"

namespace grasplab {

// Parses a descriptor; throws InputError listing every syntax and schema problem. Does not check
// assets or plugins (validateExperiment does). `source_name` is the file name used in messages.
ExperimentSpec parseExperiment(const std::string& toml_text, const std::string& source_name);

// Reads and parses a file; a missing or unreadable file is an InputError naming it.
ExperimentSpec loadExperimentFile(const std::string& path);

}  // namespace grasplab
