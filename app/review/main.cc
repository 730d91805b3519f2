// flue-review PROJECT: the operator's review of an unwrapped chimney wall
// (GLFW + Dear ImGui + OpenGL). The flags fill AppOptions and pick the
// platform; App does the rest.

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <imgui.h>

#include "app/review/platform.h"
#include "app/review/review_app.h"
#include "app/review/script.h"
#include "io/allocator.h"

int main(int argc, char** argv) {
  flue::KeepFreedMemoryForReuse();
  flue::review::AppOptions o;
  CLI::App cli(
      "flue-review: review an unwrapped chimney wall, mark defects and see the images that saw "
      "them. Defects are saved in the project's database as they are made.\n\nMouse: drag pans "
      "(middle button always), wheel zooms, left click marks in point mode or selects, drag in "
      "box mode marks a box, right click lists the source images. Keys: Ctrl+Z undo, Del "
      "removes the selected defect, F fits the wall.",
      "flue-review");
  cli.add_option("PROJECT", o.project, "Project database (`flue project DB --wall DIR ...`)")
      ->required();
  cli.add_option("--script", o.script,
                 "Replay a session: one command per line (" + flue::review::ScriptUsage() +
                     "); lines starting with # are comments; frame counts (frames, bench-pan) "
                     "at most " +
                     std::to_string(flue::review::kMaxScriptFrames));
  std::string size = "1280x800";
  cli.add_option("--size", size, "Window size WIDTHxHEIGHT")->capture_default_str();
  cli.add_option("--cache-tiles", o.cache_tiles, "Tile textures kept")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  bool offscreen = false;
  cli.add_flag("--offscreen", offscreen,
               "With --script: render headless on OSMesa, no display needed (batch mode)");
  CLI11_PARSE(cli, argc, argv);
  int width = 0, height = 0;
  if (std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2 || width <= 0 || height <= 0) {
    std::cerr << "flue-review: --size '" << size << "': expected WIDTHxHEIGHT\n";
    return 2;
  }
  if (offscreen && o.script.empty()) {
    std::cerr << "flue-review: --offscreen needs --script (there is no one to click)\n";
    return 2;
  }

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini next to the user's files
  ImGui::StyleColorsDark();
  int rc = 0;
  try {
    std::unique_ptr<flue::review::Platform> platform;
    if (offscreen)
      platform = std::make_unique<flue::review::OffscreenPlatform>(width, height);
    else  // scripts and benchmarks run unthrottled
      platform = std::make_unique<flue::review::WindowPlatform>(width, height, o.script.empty());
    flue::review::App app(o);
    rc = app.Run(*platform);
  } catch (const std::exception& e) {
    std::cerr << "flue-review: " << e.what() << "\n";
    rc = 1;
  }
  ImGui::DestroyContext();
  return rc;
}
