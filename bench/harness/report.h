#pragma once
/// \file report.h
/// Provenance for the report (machine, compiler, flags, ISA, commit) and the table printer.
#include <nlohmann/json.hpp>

namespace boxwood::bench {

/// Adds `machine` and `build` (compiler, flags, build type, ISA, git commit) to `report`.
void add_provenance(nlohmann::ordered_json& report);

}  // namespace boxwood::bench
