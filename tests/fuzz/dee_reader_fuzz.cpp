// libFuzzer target: the .dee reader on arbitrary bytes. Every input must either open and load
// each element, or be refused with DeeError; anything else (a crash, a sanitizer report, an
// exception of another type, an endless loop) is a finding.
#include <cstddef>
#include <cstdint>

#include "core/geometry/dee_file.h"
#include "tests/fuzz/fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static de::fuzz::InputFile file("dee");
  const std::string path = file.hold(data, size);
  try {
    de::DeeReader reader(path);
    for (std::size_t i = 0; i < reader.index().size(); ++i) (void)reader.load(i);
    (void)reader.load_all();
  } catch (const de::DeeError&) {
  }
  return 0;
}
