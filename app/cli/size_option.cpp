#include "size_option.h"

#include <cstdio>

#include "burrow/error.h"

namespace burrow::cli {

std::pair<int, int> parse_size(const std::string& text) {
  if (text == "720p")
    return {1280, 720};
  if (text == "1080p")
    return {1920, 1080};
  if (text == "4K" || text == "4k")
    return {3840, 2160};
  int w = 0, h = 0;
  char x = 0;
  if (std::sscanf(text.c_str(), "%d%c%d", &w, &x, &h) != 3 || (x != 'x' && x != 'X')) {
    throw ParameterError("--size '" + text + "'; expected WxH (e.g. 1280x720), 720p, 1080p or 4K");
  }
  return {w, h};
}

}  // namespace burrow::cli
