#include "server/domain/job_archive.h"

#include <archive.h>
#include <archive_entry.h>

#include <ctime>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/util/atomic_file.h"
#include "server/domain/job.h"

namespace de {

namespace fs = std::filesystem;

void write_job_archive(const fs::path& target, const fs::path& dir, int frames, ImageFormat format) {
  const std::string tmp = temporary_path_beside(target.string());
  archive* a = archive_write_new();
  archive_write_set_format_pax_restricted(a);
  auto fail = [&](const std::string& what) {
    const std::string why = archive_error_string(a) ? archive_error_string(a) : "unknown error";
    archive_write_free(a);
    discard_temporary(tmp);
    throw std::runtime_error(target.string() + ": " + what + ": " + why);
  };
  if (archive_write_open_filename(a, tmp.c_str()) != ARCHIVE_OK) fail("cannot create");
  std::vector<char> bytes;
  for (int i = 0; i < frames; ++i) {
    const std::string name = job_frame_name(i, format);
    std::ifstream in(dir / name, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
    archive_entry* e = archive_entry_new();
    archive_entry_set_pathname(e, name.c_str());
    archive_entry_set_size(e, la_int64_t(bytes.size()));
    archive_entry_set_filetype(e, AE_IFREG);
    archive_entry_set_perm(e, 0644);
    archive_entry_set_mtime(e, std::time(nullptr), 0);
    const bool ok =
        archive_write_header(a, e) == ARCHIVE_OK && archive_write_data(a, bytes.data(), bytes.size()) == la_ssize_t(bytes.size());
    archive_entry_free(e);
    if (!ok) fail("cannot add " + name);
  }
  if (archive_write_close(a) != ARCHIVE_OK) fail("cannot finish");
  archive_write_free(a);
  move_into_place(tmp, target.string());
}

}  // namespace de
