#pragma once
// Run artifacts (result.json, timeseries.csv, later plots): small ones are kept inline in
// SQLite (committed with the run's final state, so as durable as the state), larger ones as
// files under <data>/artifacts/<run id>/a<attempt>/<name>, written to a temporary name,
// fsync'ed and renamed before the database refers to them. Names are chosen by the server,
// never taken from a request.
#include "queue/job_queue.hpp"

#include <filesystem>
#include <string>

namespace wb::workers {

std::string sha256_hex(const std::string &bytes);

class ArtifactStore {
public:
  ArtifactStore(std::filesystem::path root, std::size_t inline_max_bytes = 64 * 1024);
  // stores bytes for (run, attempt, name) and returns the record for the artifacts table;
  // throws std::runtime_error on an I/O failure (an infrastructure failure: retried)
  queue::ArtifactRecord put(std::int64_t run_id, int attempt, const std::string &name,
                            const std::string &media_type, const std::string &bytes) const;
  // absolute path of a file artifact (rel is the stored `file` column)
  std::filesystem::path path_of(const std::string &rel) const { return root_ / rel; }
  const std::filesystem::path &root() const { return root_; }
  // removes the files of an attempt whose outcome was refused (its lease was lost)
  void remove_attempt(std::int64_t run_id, int attempt) const;

private:
  std::filesystem::path root_;
  std::size_t inline_max_;
};

} // namespace wb::workers
