#include "queue/job_queue.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace wb::queue {

using store::Db;
using store::now_ms;

bool is_terminal(const std::string &s) {
  return s == "succeeded" || s == "failed" || s == "cancelled" || s == "timed_out";
}

JobQueue::JobQueue(Writer &writer, Limits limits)
    : w_(writer), limits_(limits), rng_(std::random_device{}()) {}

void JobQueue::notify() {
  {
    std::lock_guard lk(mu_);
    changes_.fetch_add(1);
  }
  cv_.notify_all();
}

bool JobQueue::wait_for_change(std::uint64_t seen, int timeout_ms) {
  std::unique_lock lk(mu_);
  return cv_.wait_for(lk, std::chrono::milliseconds(timeout_ms),
                      [&] { return changes_.load() != seen; });
}

double JobQueue::backoff_ms(int retries) {
  const double base = limits_.backoff_base_s * std::pow(2.0, std::min(retries, 30));
  const double capped = std::min(base, limits_.backoff_max_s);
  std::lock_guard lk(rng_mu_);
  std::uniform_real_distribution<double> jitter(0.75, 1.25);
  return 1000.0 * capped * jitter(rng_);
}

namespace {

std::int64_t queued_count(Db &db) {
  auto s = db.prepare("SELECT COUNT(*) FROM runs WHERE state IN ('queued','retry_wait')");
  s.step();
  return s.i64(0);
}

std::int64_t insert_run(Db &db, const NewRun &r, const Limits &l, std::int64_t now) {
  auto s = db.prepare(
      "INSERT INTO runs(kind, preset, state, spec_json, resolved_json, spec_hash, work, "
      "idempotency_key, sweep_id, sweep_index, params_json, priority, max_retries, run_after, "
      "time_limit_s, created_at, updated_at) VALUES "
      "(?1,?2,'queued',?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?13,?13) "
      "ON CONFLICT(idempotency_key) DO NOTHING RETURNING id");
  s.bind(1, r.kind).bind(3, r.spec_json).bind(4, r.resolved_json).bind(5, r.spec_hash);
  if (r.preset.empty())
    s.bind_null(2);
  else
    s.bind(2, r.preset);
  s.bind(6, r.work).bind(7, r.idempotency_key).bind(8, r.sweep_id);
  if (r.sweep_id)
    s.bind(9, r.sweep_index);
  else
    s.bind_null(9);
  if (r.params_json.empty())
    s.bind_null(10);
  else
    s.bind(10, r.params_json);
  s.bind(11, r.priority).bind(12, l.max_retries).bind(13, now).bind(14, r.time_limit_s);
  if (s.step())
    return s.i64(0);
  return 0; // duplicate idempotency key
}

} // namespace

SubmitResult JobQueue::submit(const NewRun &r) {
  auto res = w_.run([&](Db &db) {
    SubmitResult out;
    if (r.idempotency_key) {
      auto s = db.prepare("SELECT id, spec_hash FROM runs WHERE idempotency_key = ?");
      s.bind(1, *r.idempotency_key);
      if (s.step()) {
        out.id = s.i64(0);
        out.status = s.text(1) == r.spec_hash ? SubmitResult::kDuplicate : SubmitResult::kConflict;
        return out;
      }
    }
    if (queued_count(db) >= limits_.max_queued) {
      out.status = SubmitResult::kQueueFull;
      return out;
    }
    out.id = insert_run(db, r, limits_, now_ms());
    out.status = SubmitResult::kCreated;
    return out;
  });
  if (res.status == SubmitResult::kCreated)
    notify();
  return res;
}

JobQueue::SweepResult JobQueue::submit_sweep(const std::string &mode, const std::string &base_json,
                                             const std::string &parameters_json,
                                             std::vector<NewRun> members) {
  auto res = w_.run([&](Db &db) {
    SweepResult out;
    if (queued_count(db) + static_cast<std::int64_t>(members.size()) > limits_.max_queued) {
      out.queue_full = true;
      return out;
    }
    const std::int64_t now = now_ms();
    auto s = db.prepare("INSERT INTO sweeps(created_at, mode, base_json, parameters_json, size) "
                        "VALUES (?,?,?,?,?)");
    s.bind(1, now).bind(2, mode).bind(3, base_json).bind(4, parameters_json);
    s.bind(5, static_cast<std::int64_t>(members.size()));
    s.run();
    out.sweep_id = db.last_insert_rowid();
    for (auto &m : members) {
      m.sweep_id = out.sweep_id;
      m.idempotency_key.reset();
      out.run_ids.push_back(insert_run(db, m, limits_, now));
    }
    return out;
  });
  if (!res.queue_full)
    notify();
  return res;
}

JobQueue::FinishClaim JobQueue::finish_and_claim(const std::optional<Finish> &done,
                                                 const std::string &owner) {
  auto res = w_.run([&](Db &db) {
    FinishClaim out;
    const std::int64_t now = now_ms();
    if (done) {
      auto s = db.prepare(
          "UPDATE runs SET state=?1, finished_at=?2, updated_at=?2, version=version+1, "
          "progress=CASE WHEN ?1='succeeded' THEN 1.0 ELSE progress END, "
          "progress_message=CASE WHEN ?1='succeeded' THEN 'done' ELSE progress_message END, "
          "error_code=?3, error_message=?4, summary_json=?5, result_json=?6, "
          "lease_owner=NULL, lease_expires=NULL "
          "WHERE id=?7 AND lease_owner=?8 AND attempt=?9 AND state='running'");
      s.bind(1, done->state).bind(2, now);
      if (done->error_code.empty())
        s.bind_null(3).bind_null(4);
      else
        s.bind(3, done->error_code).bind(4, done->error_message);
      if (done->summary_json.empty())
        s.bind_null(5);
      else
        s.bind(5, done->summary_json);
      if (done->result_json.empty())
        s.bind_null(6);
      else
        s.bind(6, done->result_json);
      s.bind(7, done->id).bind(8, done->owner).bind(9, done->attempt);
      s.run();
      out.finished = db.changes() == 1;
      if (out.finished) {
        db.prepare("DELETE FROM artifacts WHERE run_id=?").bind(1, done->id).run();
        for (const auto &a : done->artifacts) {
          auto ins = db.prepare("INSERT INTO artifacts(run_id, name, media_type, size, sha256, "
                                "file, content, created_at) VALUES (?,?,?,?,?,?,?,?)");
          ins.bind(1, done->id).bind(2, a.name).bind(3, a.media_type).bind(4, a.size);
          ins.bind(5, a.sha256).bind(6, a.file);
          if (a.content)
            ins.bind_blob(7, *a.content);
          else
            ins.bind_null(7);
          ins.bind(8, now);
          ins.run();
        }
      }
    }
    if (!owner.empty()) {
      auto s = db.prepare(
          "UPDATE runs SET state='running', attempt=attempt+1, lease_owner=?1, "
          "lease_expires=?2+?3, heartbeat_at=?2, claimed_at=?2, "
          "started_at=COALESCE(started_at, ?2), updated_at=?2, version=version+1, progress=0, "
          "progress_message='started', progress_at=?2 "
          "WHERE id = (SELECT id FROM runs INDEXED BY runs_claim WHERE state IN "
          "('queued','retry_wait') AND "
          "cancel_requested=0 AND run_after<=?2 ORDER BY priority DESC, run_after, id LIMIT 1) "
          "RETURNING id, attempt, kind, resolved_json, time_limit_s, work");
      s.bind(1, owner).bind(2, now).bind(3, static_cast<std::int64_t>(limits_.lease_s * 1000));
      if (s.step()) {
        Claim c;
        c.id = s.i64(0);
        c.attempt = static_cast<int>(s.i64(1));
        c.kind = s.text(2);
        c.resolved_json = s.text(3);
        c.time_limit_s = s.real(4);
        c.work = s.real(5);
        c.owner = owner;
        c.claimed_at = now;
        out.next = std::move(c);
      }
    }
    return out;
  });
  if (done || res.next)
    notify();
  return res;
}

BeatResult JobQueue::heartbeat(const std::vector<Beat> &beats) {
  if (beats.empty())
    return {};
  auto res = w_.run([&](Db &db) {
    BeatResult out;
    const std::int64_t now = now_ms();
    for (const auto &b : beats) {
      auto s = db.prepare("UPDATE runs SET lease_expires=?1+?2, heartbeat_at=?1, progress=?3, "
                          "progress_message=?4, progress_at=?1, updated_at=?1, "
                          "version=version+1 WHERE id=?5 AND lease_owner=?6 AND attempt=?7 AND "
                          "state='running' RETURNING cancel_requested");
      s.bind(1, now).bind(2, static_cast<std::int64_t>(limits_.lease_s * 1000));
      s.bind(3, std::clamp(b.progress, 0.0, 1.0)).bind(4, b.message);
      s.bind(5, b.id).bind(6, b.owner).bind(7, b.attempt);
      if (s.step()) {
        if (s.i64(0) != 0)
          out.cancel_requested.push_back(b.id);
      } else {
        out.lost.push_back(b.id);
      }
    }
    return out;
  });
  notify();
  return res;
}

CancelResult JobQueue::cancel(std::int64_t id) {
  auto res = w_.run([&](Db &db) {
    std::string state;
    {
      auto s = db.prepare("SELECT state FROM runs WHERE id=?");
      s.bind(1, id);
      if (!s.step())
        return CancelResult::kNotFound;
      state = s.text(0);
    }
    const std::int64_t now = now_ms();
    if (state == "queued" || state == "retry_wait") {
      db.prepare("UPDATE runs SET state='cancelled', cancel_requested=1, finished_at=?1, "
                 "updated_at=?1, version=version+1, error_code='cancelled', "
                 "error_message='cancelled before it started' WHERE id=?2")
          .bind(1, now)
          .bind(2, id)
          .run();
      return CancelResult::kCancelled;
    }
    if (state == "running") {
      db.prepare("UPDATE runs SET cancel_requested=1, updated_at=?1, version=version+1 "
                 "WHERE id=?2 AND cancel_requested=0")
          .bind(1, now)
          .bind(2, id)
          .run();
      return CancelResult::kRequested;
    }
    return state == "cancelled" ? CancelResult::kCancelled : CancelResult::kFinished;
  });
  if (res == CancelResult::kRequested && cancel_hook_)
    cancel_hook_(id);
  notify();
  return res;
}

void JobQueue::release_lost(Db &db, std::int64_t id, int retries, int max_retries,
                            bool cancel_requested, std::int64_t now, const std::string &code,
                            const std::string &message) {
  if (cancel_requested) {
    db.prepare("UPDATE runs SET state='cancelled', finished_at=?1, updated_at=?1, "
               "version=version+1, lease_owner=NULL, lease_expires=NULL, "
               "error_code='cancelled', error_message=?2 WHERE id=?3")
        .bind(1, now)
        .bind(2, "cancelled (" + message + ")")
        .bind(3, id)
        .run();
  } else if (retries < max_retries) {
    db.prepare("UPDATE runs SET state='retry_wait', retries=retries+1, run_after=?1, "
               "updated_at=?2, version=version+1, lease_owner=NULL, lease_expires=NULL, "
               "error_code=?3, error_message=?4, progress_message='waiting to retry' "
               "WHERE id=?5")
        .bind(1, now + static_cast<std::int64_t>(backoff_ms(retries)))
        .bind(2, now)
        .bind(3, code)
        .bind(4, message)
        .bind(5, id)
        .run();
  } else {
    db.prepare("UPDATE runs SET state='failed', finished_at=?1, updated_at=?1, "
               "version=version+1, lease_owner=NULL, lease_expires=NULL, error_code=?2, "
               "error_message=?3 WHERE id=?4")
        .bind(1, now)
        .bind(2, code)
        .bind(3, message + " (after " + std::to_string(retries) + " retries)")
        .bind(4, id)
        .run();
  }
}

bool JobQueue::retry_later(const Claim &c, const std::string &code, const std::string &message) {
  const bool ok = w_.run([&](Db &db) {
    auto s = db.prepare("SELECT retries, max_retries, cancel_requested FROM runs WHERE id=? AND "
                        "lease_owner=? AND attempt=? AND state='running'");
    s.bind(1, c.id).bind(2, c.owner).bind(3, c.attempt);
    if (!s.step())
      return false;
    const int retries = static_cast<int>(s.i64(0)), max_retries = static_cast<int>(s.i64(1));
    const bool cancel = s.i64(2) != 0;
    s.run();
    release_lost(db, c.id, retries, max_retries, cancel, now_ms(), code, message);
    return true;
  });
  notify();
  return ok;
}

bool JobQueue::requeue(const Claim &c) {
  const bool ok = w_.run([&](Db &db) {
    auto s = db.prepare("UPDATE runs SET state=CASE WHEN cancel_requested=1 THEN 'cancelled' "
                        "ELSE 'queued' END, finished_at=CASE WHEN cancel_requested=1 THEN ?1 "
                        "END, run_after=?1, updated_at=?1, version=version+1, lease_owner=NULL, "
                        "lease_expires=NULL, progress=0, progress_message='re-queued at "
                        "server stop', error_code=CASE WHEN cancel_requested=1 THEN 'cancelled' "
                        "ELSE error_code END, error_message=CASE WHEN cancel_requested=1 THEN "
                        "'cancelled (the server stopped while it ran)' ELSE error_message END "
                        "WHERE id=?2 AND lease_owner=?3 AND attempt=?4 AND "
                        "state='running'");
    s.bind(1, now_ms()).bind(2, c.id).bind(3, c.owner).bind(4, c.attempt);
    s.run();
    return db.changes() == 1;
  });
  notify();
  return ok;
}

int JobQueue::release_selected(const std::string &select_sql,
                               const std::function<void(store::Stmt &)> &bind,
                               const std::string &code, const std::string &message) {
  const int n = w_.run([&](Db &db) {
    const std::int64_t now = now_ms();
    struct Row {
      std::int64_t id;
      int retries, max_retries;
      bool cancel;
    };
    std::vector<Row> rows;
    {
      auto s = db.prepare(select_sql);
      bind(s);
      while (s.step())
        rows.push_back(
            {s.i64(0), static_cast<int>(s.i64(1)), static_cast<int>(s.i64(2)), s.i64(3) != 0});
    }
    for (const auto &r : rows)
      release_lost(db, r.id, r.retries, r.max_retries, r.cancel, now, code, message);
    return static_cast<int>(rows.size());
  });
  if (n > 0)
    notify();
  return n;
}

int JobQueue::reap() {
  return release_selected(
      "SELECT id, retries, max_retries, cancel_requested FROM runs WHERE "
      "state='running' AND lease_expires < ?",
      [](store::Stmt &s) { s.bind(1, now_ms()); }, "lease_expired",
      "the worker's lease expired (no heartbeat)");
}

int JobQueue::reclaim_other_boots(const std::string &boot_id) {
  const std::string prefix = boot_id + "/";
  return release_selected(
      "SELECT id, retries, max_retries, cancel_requested FROM runs WHERE state='running' AND "
      "substr(COALESCE(lease_owner,''), 1, ?1) <> ?2",
      [&](store::Stmt &s) { s.bind(1, static_cast<std::int64_t>(prefix.size())).bind(2, prefix); },
      "server_restart", "the server stopped while the run was in progress");
}

} // namespace wb::queue
