// A job on disk: its manifest (job.json, what describe() and the file lookups need, nothing of
// the request) and the restore of the jobs an earlier server left in the jobs folder, every
// field of a manifest checked and the frames it claims checked against the folder.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "server/domain/job.h"

namespace de {

nlohmann::json manifest_json(const Job& j);

// The entries of a folder, sorted by path; throws std::runtime_error if it cannot be listed.
std::vector<std::filesystem::directory_entry> job_folder_entries(const std::filesystem::path& dir);

// One line on stderr: why an entry of the jobs folder is not restored (hostile names and
// reasons are cut short and their control bytes replaced).
void log_not_restored(const std::string& entry, const std::string& why);

struct RestoredJob {
  std::shared_ptr<Job> job;
  bool changed = false;  // its manifest must be rewritten
};

// One entry of the jobs folder as the job its manifest describes, after removing what a killed
// process left half-written there. An unfinished job was cut short by a killed process: it
// becomes interrupted with the frames it had finished. Throws (std::runtime_error,
// RequestError) saying why the entry is not a job.
RestoredJob restore_job_folder(const std::filesystem::directory_entry& entry);

}  // namespace de
