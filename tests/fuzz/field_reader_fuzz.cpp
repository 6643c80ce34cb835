// libFuzzer target: the raw scalar-field reader with its JSON sidecar. The input is the
// sidecar's text, a NUL byte, then the raw values; every input must be read or refused with
// FieldError, naming the file.
#include <stdlib.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "approx/field/field_io.h"

namespace {

void write(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

// A folder in memory (/dev/shm) for this process's two files, removed with its contents at exit.
struct Folder {
  std::string path;
  Folder() {
    char tmpl[] = "/dev/shm/de-fuzz-field-XXXXXX";
    if (!::mkdtemp(tmpl)) std::abort();
    path = tmpl;
  }
  ~Folder() {
    std::remove((path + "/f.raw").c_str());
    std::remove((path + "/f.raw.json").c_str());
    std::remove(path.c_str());
  }
};
const std::string& folder() {
  static const Folder f;
  return f.path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::uint8_t* nul = std::find(data, data + size, std::uint8_t(0));
  const std::size_t sidecar = std::size_t(nul - data);
  const std::size_t raw = sidecar < size ? size - sidecar - 1 : 0;
  write(folder() + "/f.raw.json", data, sidecar);
  write(folder() + "/f.raw", data + std::min(size, sidecar + 1), raw);
  try {
    (void)de::read_field(folder() + "/f.raw");
  } catch (const de::FieldError&) {
  }
  return 0;
}
