#pragma once
// The REST resources of /v1 (docs/API.md): runs, sweeps, presets, schemas, health and
// metrics. Handlers validate, write through the queue (group commit) or read through a reader
// connection, and answer; no simulation runs on an HTTP thread. Every expected failure is
// thrown as ApiError and becomes application/problem+json in server/http.
#include "api/json_guard.hpp"
#include "api/metrics.hpp"
#include "api/plot_cache.hpp"
#include "api/types.hpp"
#include "queue/job_queue.hpp"
#include "store/db.hpp"
#include "workers/artifact_store.hpp"
#include "workers/pool.hpp"

#include <atomic>
#include <functional>

namespace wb::api {

struct ApiConfig {
  JsonLimits json;
  int max_sweep_runs = 2000; // members per sweep
  int max_sweep_parameters = 4;
  double default_time_limit_s = 600; // per run
  double max_time_limit_s = 3600;
  double max_work = 2e8; // blade-element evaluations per run (2 wings); CFD: study/cfd_run.hpp
  double max_cfd_memory_bytes = 2048.0 * 1024 * 1024; // a CFD run's solver and fields [B]
  int max_wait_s = 30;                                // long poll
  int max_long_polls = 16; // concurrent long polls (each holds an HTTP thread)
  int max_page = 500;      // list page size
  std::string version = "0.1.0";
};

class Api {
public:
  Api(ApiConfig cfg, queue::JobQueue &q, store::ReaderPool &readers,
      const workers::ArtifactStore &artifacts, const workers::WorkerPool *pool,
      const HttpMetrics &http_metrics);

  Response submit_run(const Request &);
  Response validate_run(const Request &); // POST /v1/validate: the checks of submit, no run
  Response get_run(const Request &);
  Response list_runs(const Request &);
  Response cancel_run(const Request &);
  Response get_result(const Request &);
  Response list_artifacts(const Request &);
  Response get_artifact(const Request &);

  Response submit_sweep(const Request &);
  Response get_sweep(const Request &);
  Response list_sweeps(const Request &);
  Response sweep_table(const Request &);

  // plots (api/plots.cpp): the stored standard plots and plots rendered on request, cached
  Response list_plots(const Request &); // GET /v1/runs/{id}/plots
  Response get_plot(const Request &);   // GET /v1/runs/{id}/plots/{name}.png
  Response sweep_plot(const Request &); // GET /v1/sweeps/{id}/plot.png

  Response list_presets(const Request &);
  Response get_preset(const Request &);
  Response list_schemas(const Request &);
  Response get_schema(const Request &);

  Response healthz(const Request &);
  Response readyz(const Request &);
  Response metrics(const Request &);
  Response index(const Request &); // GET /v1: links to the resources

  void set_ready(bool r) { ready_.store(r); }
  void set_writer_stats(std::function<queue::Writer::Stats()> f) { q_writer_stats_ = std::move(f); }
  void set_plot_renderer(workers::PlotRenderer *r) { plots_ = r; }
  const ApiConfig &config() const { return cfg_; }
  PlotCache::Stats plot_cache_stats() const { return plot_cache_.stats(); }

private:
  struct Prepared { // a validated run, ready to insert
    queue::NewRun run;
  };
  Prepared prepare_run(const nlohmann::json &spec, const std::string &where,
                       const std::vector<std::string> &sets);
  Prepared parse_submission(const Request &req);
  struct StoredArtifact {
    std::string media_type, sha256, bytes;
  };
  bool load_artifact(store::Db &db, std::int64_t id, const std::string &name,
                     StoredArtifact &out) const;
  nlohmann::json load_result_document(std::int64_t id); // result.json with its time series
  workers::PlotRenderer &renderer() const;
  nlohmann::json run_view(store::Db &db, std::int64_t id, std::string *etag);
  std::int64_t id_param(const Request &req, const char *what);
  int page_limit(const Request &req) const; // ?limit=, 1..max_page, default 50

  ApiConfig cfg_;
  queue::JobQueue &q_;
  store::ReaderPool &readers_;
  const workers::ArtifactStore &artifacts_;
  const workers::WorkerPool *pool_;
  const HttpMetrics &http_metrics_;
  std::atomic<int> long_polls_{0};
  std::atomic<bool> ready_{false};
  std::function<queue::Writer::Stats()> q_writer_stats_;
  workers::PlotRenderer *plots_ = nullptr;
  PlotCache plot_cache_;
};

std::string iso8601_ms(std::int64_t ms);
Response json_response(int status, const nlohmann::json &doc); // UTF-8 errors replaced
std::string run_href(std::int64_t id);                         // "/v1/runs/7"
std::string run_state_or_404(store::Db &db, std::int64_t id);  // 404 when there is no run

} // namespace wb::api
