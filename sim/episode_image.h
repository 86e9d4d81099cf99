#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "sim/scenario.h"
#include "sim/trajectory.h"

namespace flotilla::sim {

// Pictures of a recorded episode, drawn with Cairo like the paper's Figure 7: the arena,
// targets, obstacles with their critical radius (dynamic ones with their drift), the paths so
// far, communication links at four instants, contacts marked, and a caption line. Data path:
// Trajectory -> one ARGB surface -> a PNG file (`flotilla render`) or RGB bytes (the Python
// module's render()).

// Writes the picture, size x size pixels, to `path`.
Status WriteEpisodePng(const ScenarioConfig& cfg, const Trajectory& t, const std::string& caption,
                       int size, const std::string& path);

// The picture as size * size * 3 bytes, rows top to bottom, RGB.
Result<std::vector<uint8_t>> EpisodeRgb(const ScenarioConfig& cfg, const Trajectory& t,
                                        const std::string& caption, int size);

}  // namespace flotilla::sim
