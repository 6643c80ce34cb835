// Batch jobs: submit, list, describe, cancel or delete, and fetch their frames and archive.
#include "server/transport/api_routes.h"

#include <fstream>

#include "server/transport/url_values.h"

namespace de {

namespace {

using httplib::Request;
using httplib::Response;

NotFound no_job(const std::string& id) { return NotFound("id", "no job with id " + id); }

void send_file(Response& res, const std::filesystem::path& path, const std::string& type) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InternalFailure("", "cannot read " + path.filename().string());
  res.set_content(std::string(std::istreambuf_iterator<char>(in), {}), type);
}

void submit_job(ApiContext& api, const Request& req, Response& res) {
  const JobRequest job = parse_job_request(parse_json_body(req.body));
  api.renders.check_work(job.frame.settings, job.frame.accumulate);  // each frame's
  const std::string id = api.jobs.submit(job);
  send_json(res, job_json(*api.jobs.describe(id)), 202);
  res.set_header("Location", job_url(id));
}

void list_jobs(ApiContext& api, const Request&, Response& res) { send_json(res, job_list_json(api.jobs.list())); }

void get_job(ApiContext& api, const Request& req, Response& res) {
  const auto j = api.jobs.describe(req.matches[1]);
  if (!j) throw no_job(req.matches[1]);
  send_json(res, job_json(*j));
}

void delete_job(ApiContext& api, const Request& req, Response& res) {
  switch (api.jobs.cancel_or_delete(req.matches[1])) {
    case JobManager::Removal::cancelled: return send_json(res, job_json(*api.jobs.describe(req.matches[1])));
    case JobManager::Removal::deleted: res.status = 204; return;
    case JobManager::Removal::not_found: throw no_job(req.matches[1]);
  }
}

void get_job_frame(ApiContext& api, const Request& req, Response& res) {
  const std::string id = req.matches[1], n = req.matches[2];
  if (!api.jobs.describe(id)) throw no_job(id);
  const auto frame = api.jobs.frame_file(id, int(url_integer(n, "n", 0, kMaxJobFrames)));
  if (!frame) throw NotFound("n", "job " + id + " has no finished frame " + n);
  send_file(res, frame->path, format_info(frame->format).mime);
}

void get_job_archive(ApiContext& api, const Request& req, Response& res) {
  const std::string id = req.matches[1];
  const auto path = api.jobs.archive_file(id);
  if (!path) throw no_job(id);
  res.set_header("Content-Disposition", "attachment; filename=\"job-" + id + ".tar\"");
  send_file(res, *path, "application/x-tar");
}

}  // namespace

std::vector<ApiRoute> job_routes() {
  return {
      {{"POST", "/api/v1/jobs", false}, submit_job},
      {{"GET", "/api/v1/jobs", false}, list_jobs},
      {{"GET", "/api/v1/jobs/{id}", false}, get_job},
      {{"DELETE", "/api/v1/jobs/{id}", false}, delete_job},
      {{"GET", "/api/v1/jobs/{id}/frames/{n}", false}, get_job_frame},
      {{"GET", "/api/v1/jobs/{id}/archive", false}, get_job_archive},
  };
}

}  // namespace de
