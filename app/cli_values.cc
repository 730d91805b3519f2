// Values shared by several commands' options.

#include <cstdio>

#include "app/commands.h"
#include "io/error.h"

namespace flue::app {

void ParseSize(const std::string& option, const std::string& text, int& width, int& height) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w <= 0 || h <= 0) {
    std::string message = option;
    message += " '" + text + "': expected WIDTHxHEIGHT in pixels, e.g. 960x600";
    throw InputError(message);
  }
  width = w;
  height = h;
}

}  // namespace flue::app
