// /healthz (the process answers), /readyz (database writable and workers running),
// /metrics (Prometheus text) and the /v1 index.
#include "api/api.hpp"

#include <sstream>

namespace wb::api {

using nlohmann::json;

Response Api::healthz(const Request &) {
  Response r;
  r.body = json{{"status", "ok"}, {"version", cfg_.version}}.dump();
  return r;
}

Response Api::readyz(const Request &) {
  Response r;
  std::string problem;
  try {
    auto db = readers_.acquire();
    auto s = db->prepare("SELECT COUNT(*) FROM runs WHERE state='queued'");
    s.step();
  } catch (const std::exception &e) {
    problem = "database not readable";
  }
  if (!ready_.load())
    problem = "starting or stopping";
  if (!problem.empty()) {
    r.status = 503;
    r.body = json{{"status", "not ready"}, {"reason", problem}}.dump();
    return r;
  }
  r.body = json{{"status", "ready"}, {"workers", pool_ ? pool_->size() : 0}}.dump();
  return r;
}

Response Api::metrics(const Request &) {
  std::ostringstream out;
  out << "# HELP wingbeat_runs Runs in the database by state.\n# TYPE wingbeat_runs gauge\n";
  std::map<std::string, long long> by_state;
  for (const char *st : queue::kStates)
    by_state[st] = 0;
  {
    auto db = readers_.acquire();
    auto s = db->prepare("SELECT state, COUNT(*) FROM runs GROUP BY state");
    while (s.step())
      by_state[s.text(0)] = s.i64(1);
  }
  for (const auto &[st, n] : by_state)
    out << "wingbeat_runs{state=\"" << st << "\"} " << n << "\n";
  out << "# HELP wingbeat_queue_depth Runs waiting to be claimed (queued + retry_wait).\n"
         "# TYPE wingbeat_queue_depth gauge\nwingbeat_queue_depth "
      << by_state["queued"] + by_state["retry_wait"] << "\n";
  if (pool_) {
    const auto &ps = pool_->stats();
    out << "# HELP wingbeat_workers_busy Workers running a job.\n"
           "# TYPE wingbeat_workers_busy gauge\nwingbeat_workers_busy "
        << pool_->busy() << "\n# HELP wingbeat_workers Worker threads.\n"
        << "# TYPE wingbeat_workers gauge\nwingbeat_workers " << pool_->size() << "\n";
    out << "# HELP wingbeat_runs_finished_total Runs finished by this process, by outcome.\n"
           "# TYPE wingbeat_runs_finished_total counter\n";
    out << "wingbeat_runs_finished_total{state=\"succeeded\"} " << ps.succeeded.load() << "\n";
    out << "wingbeat_runs_finished_total{state=\"failed\"} " << ps.failed.load() << "\n";
    out << "wingbeat_runs_finished_total{state=\"cancelled\"} " << ps.cancelled.load() << "\n";
    out << "wingbeat_runs_finished_total{state=\"timed_out\"} " << ps.timed_out.load() << "\n";
    out << "# HELP wingbeat_runs_retried_total Infrastructure failures sent to retry_wait.\n"
           "# TYPE wingbeat_runs_retried_total counter\nwingbeat_runs_retried_total "
        << ps.retried.load() << "\n";
    out << "# HELP wingbeat_run_duration_seconds Claim-to-outcome time of runs.\n"
           "# TYPE wingbeat_run_duration_seconds histogram\n";
    long long cum = 0;
    for (std::size_t i = 0; i <= std::size(workers::PoolStats::kBuckets); ++i) {
      cum += ps.bucket_counts[i].load();
      out << "wingbeat_run_duration_seconds_bucket{le=\"";
      if (i < std::size(workers::PoolStats::kBuckets))
        out << workers::PoolStats::kBuckets[i];
      else
        out << "+Inf";
      out << "\"} " << cum << "\n";
    }
    out << "wingbeat_run_duration_seconds_sum " << ps.duration_sum_s.load() << "\n";
    out << "wingbeat_run_duration_seconds_count " << ps.duration_count.load() << "\n";
  }
  out << "# HELP wingbeat_http_requests_total HTTP requests answered, by method and code.\n"
         "# TYPE wingbeat_http_requests_total counter\n";
  for (const auto &[k, n] : http_metrics_.snapshot())
    out << "wingbeat_http_requests_total{method=\"" << k.first << "\",code=\"" << k.second << "\"} "
        << n << "\n";
  const auto ws = q_writer_stats_ ? q_writer_stats_() : queue::Writer::Stats{};
  out << "# HELP wingbeat_db_transactions_total Write transactions (group commits).\n"
         "# TYPE wingbeat_db_transactions_total counter\nwingbeat_db_transactions_total "
      << ws.transactions << "\n# HELP wingbeat_db_operations_total Write operations "
      << "committed in those transactions.\n# TYPE wingbeat_db_operations_total counter\n"
      << "wingbeat_db_operations_total " << ws.operations << "\n";
  const PlotCache::Stats pc = plot_cache_.stats();
  out << "# HELP wingbeat_plots_rendered_total Plots rendered (run artifacts and requests).\n"
         "# TYPE wingbeat_plots_rendered_total counter\nwingbeat_plots_rendered_total "
      << (plots_ ? plots_->rendered() : 0)
      << "\n# HELP wingbeat_plot_requests_refused_total Plot requests refused (503) because "
         "the renderer's queue was full.\n# TYPE wingbeat_plot_requests_refused_total counter\n"
         "wingbeat_plot_requests_refused_total "
      << (plots_ ? plots_->refused() : 0)
      << "\n# HELP wingbeat_plot_cache_hits_total Plot requests answered from the cache.\n"
         "# TYPE wingbeat_plot_cache_hits_total counter\nwingbeat_plot_cache_hits_total "
      << pc.hits
      << "\n# HELP wingbeat_plot_cache_misses_total Plot requests rendered anew.\n"
         "# TYPE wingbeat_plot_cache_misses_total counter\nwingbeat_plot_cache_misses_total "
      << pc.misses
      << "\n# HELP wingbeat_plot_cache_bytes Bytes of plots held in the cache.\n"
         "# TYPE wingbeat_plot_cache_bytes gauge\nwingbeat_plot_cache_bytes "
      << pc.bytes << "\n";
  Response r;
  r.content_type = "text/plain; version=0.0.4";
  r.body = out.str();
  return r;
}

Response Api::index(const Request &) {
  Response r;
  r.body = json{{"service", "wingbeat"},
                {"version", cfg_.version},
                {"links",
                 {{"runs", "/v1/runs"},
                  {"sweeps", "/v1/sweeps"},
                  {"presets", "/v1/presets"},
                  {"schemas", "/v1/schemas"},
                  {"health", "/healthz"},
                  {"ready", "/readyz"},
                  {"metrics", "/metrics"}}}}
               .dump();
  return r;
}

} // namespace wb::api
