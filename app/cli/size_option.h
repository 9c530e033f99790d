#pragma once
// The --size option of render and demo: WxH in pixels, or 720p, 1080p, 4K.

#include <string>
#include <utility>

namespace burrow::cli {

/// Width and height of `text`; throws ParameterError naming it otherwise (the renderer
/// checks the range and evenness).
[[nodiscard]] std::pair<int, int> parse_size(const std::string& text);

}  // namespace burrow::cli
