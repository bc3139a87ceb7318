#pragma once
// TOML case files. Unknown keys and invalid values are CaseErrors naming the
// key and the accepted range; plug-in parameters are checked by the plug-in.
#include <filesystem>
#include <string>
#include <vector>

#include "mpe/case.hpp"

namespace mpe {

// Loads a case; `overrides` are "dotted.key=value" strings (value in TOML
// syntax, bare words taken as strings) applied before validation, e.g.
// "time.end=1.5" or "body.0.motion.speed=0.7".
Case load_case(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
Case parse_case(const std::string& toml_text, const std::vector<std::string>& overrides = {},
                const std::string& source = "case");

}  // namespace mpe
