#pragma once
// The library's version. A checkpoint records it with the configuration of every stage it
// holds (LirfPipeline::save), since another version may compute another result from the same
// configuration. CMakeLists.txt refuses to configure unless project(VERSION) says the same.
#include <string_view>

namespace lirf {

inline constexpr std::string_view version = "0.1.0";

}  // namespace lirf
