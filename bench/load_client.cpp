// wb_load: a bounded load test of wingbeat-server on 127.0.0.1 (docs/PERFORMANCE.md,
// bench/load.sh). Three phases against one server:
//   busy  - submits enough medium runs to keep every worker simulating for the whole test;
//   get   - C connections GET /v1/runs/{id} for S seconds (while the workers are busy);
//   post  - C connections POST small runs for S seconds (still busy);
//   e2e   - on an idle server: N tiny runs submitted from C connections, timed from the
//           first submission to the last run seen succeeded (runs/s end to end).
// Prints one JSON object; counts every non-2xx answer as an error and checks at the end that
// every submitted run exists and reached a terminal state (lost = submitted - found).
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <iostream>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

struct Args {
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string phase = "all"; // busy+get+post | e2e | all
  int connections = 8;
  double seconds = 10;
  int tiny_runs = 2000;
  int busy_runs = 40;
};

const char *kTiny = R"({"preset":"blowfly-lehmann","simulation":{"blades":5,"steps_per_cycle":80},
  "output":{"time_series":false,"csv":false}})";
// 2e7 blade-element evaluations, about 0.7 s on one core (above the child threshold: these
// run in child processes, as large runs do); 40 of them keep 2 workers busy for ~14 s
const char *kBusy =
    R"({"preset":"blowfly-lehmann","simulation":{"blades":100,"steps_per_cycle":10000,
  "cycles":10},"output":{"time_series":false,"csv":false}})";

struct Stats {
  std::mutex mu;
  std::vector<double> ms;
  long long errors = 0;
  void add(double v, bool ok) {
    std::lock_guard lk(mu);
    ms.push_back(v);
    errors += ok ? 0 : 1;
  }
  json report(double seconds) {
    std::lock_guard lk(mu);
    std::sort(ms.begin(), ms.end());
    auto pct = [&](double p) {
      return ms.empty() ? 0.0 : ms[std::min(ms.size() - 1, std::size_t(p * double(ms.size())))];
    };
    return {{"requests", ms.size()},
            {"errors", errors},
            {"rps", double(ms.size()) / seconds},
            {"p50_ms", pct(0.50)},
            {"p90_ms", pct(0.90)},
            {"p99_ms", pct(0.99)},
            {"max_ms", ms.empty() ? 0.0 : ms.back()}};
  }
};

std::unique_ptr<httplib::Client> client(const Args &a) {
  auto c = std::make_unique<httplib::Client>(a.host, a.port);
  c->set_keep_alive(true);
  c->set_tcp_nodelay(true);
  c->set_read_timeout(60, 0);
  return c;
}

std::int64_t submit(httplib::Client &c, const char *spec, bool *ok = nullptr) {
  auto r = c.Post("/v1/runs", spec, "application/json");
  const bool good = r && r->status == 202;
  if (ok)
    *ok = good;
  if (!good)
    return 0;
  return json::parse(r->body).value("id", std::int64_t(0));
}

// runs in a state, from /metrics (cheap: one GROUP BY)
std::map<std::string, long long> states(httplib::Client &c) {
  std::map<std::string, long long> out;
  auto r = c.Get("/metrics");
  if (!r)
    return out;
  std::istringstream in(r->body);
  std::string line;
  while (std::getline(in, line)) {
    const std::string key = "wingbeat_runs{state=\"";
    for (const char *counter : {"wingbeat_db_transactions_total ", "wingbeat_db_operations_total "})
      if (line.rfind(counter, 0) == 0)
        out[std::string(counter, std::strlen(counter) - 1)] =
            std::stoll(line.substr(std::strlen(counter)));
    if (line.rfind(key, 0) == 0) {
      const auto q = line.find('"', key.size());
      out[line.substr(key.size(), q - key.size())] = std::stoll(line.substr(line.find(' ') + 1));
    }
  }
  return out;
}

template <class F> json hammer(const Args &a, F request) {
  Stats st;
  std::atomic<bool> stop{false};
  std::vector<std::thread> ts;
  const auto t0 = Clock::now();
  for (int i = 0; i < a.connections; ++i)
    ts.emplace_back([&, i] {
      auto c = client(a);
      while (!stop.load()) {
        const auto s = Clock::now();
        const bool ok = request(*c, i);
        st.add(std::chrono::duration<double, std::milli>(Clock::now() - s).count(), ok);
      }
    });
  std::this_thread::sleep_for(std::chrono::duration<double>(a.seconds));
  stop = true;
  for (auto &t : ts)
    t.join();
  return st.report(std::chrono::duration<double>(Clock::now() - t0).count());
}

} // namespace

int main(int argc, char **argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--host")
      a.host = v;
    else if (k == "--port")
      a.port = std::stoi(v);
    else if (k == "--phase")
      a.phase = v;
    else if (k == "--connections")
      a.connections = std::stoi(v);
    else if (k == "--seconds")
      a.seconds = std::stod(v);
    else if (k == "--tiny-runs")
      a.tiny_runs = std::stoi(v);
    else if (k == "--busy-runs")
      a.busy_runs = std::stoi(v);
    else {
      std::cerr << "wb_load: unknown option " << k << "\n";
      return 64;
    }
  }
  json out = {{"connections", a.connections}, {"seconds", a.seconds}};
  auto c = client(a);
  std::vector<std::int64_t> submitted;
  std::mutex sub_mu;
  long long submit_errors = 0;

  if (a.phase == "all" || a.phase == "busy") {
    for (int i = 0; i < a.busy_runs; ++i) {
      bool ok = false;
      const auto id = submit(*c, kBusy, &ok);
      submit_errors += ok ? 0 : 1;
      if (ok)
        submitted.push_back(id);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const auto st = states(*c);
    out["busy"] = {{"runs_submitted", a.busy_runs},
                   {"running_at_start", st.count("running") ? st.at("running") : 0}};
    const std::int64_t probe = submitted.empty() ? 1 : submitted.front();
    out["get"] = hammer(a, [&](httplib::Client &cl, int) {
      auto r = cl.Get("/v1/runs/" + std::to_string(probe));
      return r && r->status == 200;
    });
    out["post"] = hammer(a, [&](httplib::Client &cl, int) {
      bool ok = false;
      const auto id = submit(cl, kTiny, &ok);
      if (ok) {
        std::lock_guard lk(sub_mu);
        submitted.push_back(id);
      }
      return ok;
    });
    const auto st2 = states(*c);
    out["busy"]["running_at_end"] = st2.count("running") ? st2.at("running") : 0;
    // cancel what is left so the e2e phase starts on an idle server
    for (auto id : submitted)
      c->Post("/v1/runs/" + std::to_string(id) + "/cancel", "", "application/json");
    for (int i = 0; i < 600; ++i) {
      const auto s = states(*c);
      if ((s.count("running") ? s.at("running") : 0) == 0 &&
          (s.count("queued") ? s.at("queued") : 0) == 0)
        break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }

  if (a.phase == "all" || a.phase == "e2e") {
    std::vector<std::int64_t> tiny;
    std::atomic<int> next{0};
    std::atomic<long long> errs{0};
    const auto before = states(*c);
    const long long done_before = before.count("succeeded") ? before.at("succeeded") : 0;
    const auto t0 = Clock::now();
    std::vector<std::thread> ts;
    for (int i = 0; i < a.connections; ++i)
      ts.emplace_back([&] {
        auto cl = client(a);
        while (next.fetch_add(1) < a.tiny_runs) {
          bool ok = false;
          const auto id = submit(*cl, kTiny, &ok);
          if (!ok) {
            errs++;
            continue;
          }
          std::lock_guard lk(sub_mu);
          tiny.push_back(id);
        }
      });
    for (auto &t : ts)
      t.join();
    const double submit_s = std::chrono::duration<double>(Clock::now() - t0).count();
    long long done = 0;
    for (int i = 0; i < 12000; ++i) {
      const auto s = states(*c);
      done = (s.count("succeeded") ? s.at("succeeded") : 0) - done_before;
      if (done >= static_cast<long long>(tiny.size()))
        break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const double total_s = std::chrono::duration<double>(Clock::now() - t0).count();
    const auto after = states(*c);
    auto delta = [&](const char *k) {
      return (after.count(k) ? after.at(k) : 0) - (before.count(k) ? before.at(k) : 0);
    };
    const long long tx = delta("wingbeat_db_transactions_total"),
                    ops = delta("wingbeat_db_operations_total");
    out["e2e"] = {{"runs", a.tiny_runs},
                  {"accepted", tiny.size()},
                  {"errors", errs.load()},
                  {"submit_s", submit_s},
                  {"submitted_per_s", double(tiny.size()) / submit_s},
                  {"total_s", total_s},
                  {"succeeded", done},
                  {"runs_per_s_end_to_end", double(done) / total_s},
                  {"db_transactions", tx},
                  {"db_operations", ops},
                  {"operations_per_transaction", tx > 0 ? double(ops) / double(tx) : 0.0}};
    submitted.insert(submitted.end(), tiny.begin(), tiny.end());
  }

  // every submitted run exists and is terminal (or, for the busy phase, cancelled)
  std::set<std::int64_t> ids(submitted.begin(), submitted.end());
  long long found = 0, not_terminal = 0;
  for (auto id : ids) {
    auto r = c->Get("/v1/runs/" + std::to_string(id));
    if (!r || r->status != 200)
      continue;
    ++found;
    const std::string s = json::parse(r->body).value("status", "");
    if (s != "succeeded" && s != "cancelled" && s != "failed" && s != "timed_out")
      ++not_terminal;
  }
  out["check"] = {{"submitted", ids.size()},
                  {"duplicated_ids", submitted.size() - ids.size()},
                  {"found", found},
                  {"lost", static_cast<long long>(ids.size()) - found},
                  {"not_terminal", not_terminal},
                  {"submit_errors_busy_phase", submit_errors}};
  std::cout << out.dump(2) << std::endl;
  return 0;
}
