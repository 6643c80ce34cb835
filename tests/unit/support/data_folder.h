// A data folder for the server's tests: the population and helix scenes as .dee files, a
// damaged file and a hidden one.
#pragma once

#include <fstream>

#include "core/demo/demo_scenes.h"
#include "core/geometry/dee_file.h"
#include "tests/unit/support/temp_dir.h"

namespace de {

struct DataFolder {
  TempDir dir;
  DataFolder() {
    write_dee(dir.file("population.dee"), demo_scene("population"));
    write_dee(dir.file("helix.dee"), demo_scene("helix"));
    std::ofstream(dir.file("bad.dee")) << "not a dee file";
    std::ofstream(dir.file(".hidden.dee")) << "x";
  }
};

}  // namespace de
