#include "store/db.hpp"

#include "store/migrations.hpp"

#include <chrono>
#include <sqlite3.h>

namespace wb::store {

bool DbError::busy() const {
  const int primary = code_ & 0xff;
  return primary == SQLITE_BUSY || primary == SQLITE_LOCKED;
}

std::int64_t now_ms() {
  using namespace std::chrono;
  return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

Stmt::~Stmt() {
  if (s_ && owned_) {
    sqlite3_finalize(s_);
  } else if (s_) {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
}

Stmt &Stmt::bind(int i, std::int64_t v) {
  db_->check(sqlite3_bind_int64(s_, i, v), "bind");
  return *this;
}
Stmt &Stmt::bind(int i, double v) {
  db_->check(sqlite3_bind_double(s_, i, v), "bind");
  return *this;
}
Stmt &Stmt::bind(int i, const std::string &v) {
  db_->check(sqlite3_bind_text(s_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT),
             "bind");
  return *this;
}
Stmt &Stmt::bind_blob(int i, const std::string &bytes) {
  db_->check(
      sqlite3_bind_blob(s_, i, bytes.data(), static_cast<int>(bytes.size()), SQLITE_TRANSIENT),
      "bind");
  return *this;
}
Stmt &Stmt::bind_null(int i) {
  db_->check(sqlite3_bind_null(s_, i), "bind");
  return *this;
}

bool Stmt::step() {
  const int rc = sqlite3_step(s_);
  if (rc == SQLITE_ROW)
    return true;
  if (rc == SQLITE_DONE)
    return false;
  db_->check(rc, std::string("step: ") + sqlite3_sql(s_));
  return false;
}
void Stmt::run() {
  while (step()) {
  }
}
std::int64_t Stmt::i64(int c) const { return sqlite3_column_int64(s_, c); }
double Stmt::real(int c) const { return sqlite3_column_double(s_, c); }
std::string Stmt::text(int c) const {
  const auto *p = sqlite3_column_text(s_, c);
  const int n = sqlite3_column_bytes(s_, c);
  return p ? std::string(reinterpret_cast<const char *>(p), static_cast<std::size_t>(n))
           : std::string();
}
std::optional<std::string> Stmt::opt_text(int c) const {
  if (is_null(c))
    return std::nullopt;
  return text(c);
}
std::optional<std::int64_t> Stmt::opt_i64(int c) const {
  if (is_null(c))
    return std::nullopt;
  return i64(c);
}
bool Stmt::is_null(int c) const { return sqlite3_column_type(s_, c) == SQLITE_NULL; }
int Stmt::columns() const { return sqlite3_column_count(s_); }
std::string Stmt::column_name(int c) const { return sqlite3_column_name(s_, c); }

Db::Db(const std::string &path, const OpenOptions &opt) {
  const int flags =
      (opt.read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE)) |
      SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw DbError(rc, "cannot open database '" + path + "': " + msg);
  }
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, opt.busy_timeout_ms);
  if (!opt.read_only)
    exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON");
}

Db::~Db() {
  for (auto &[sql, s] : cache_)
    sqlite3_finalize(s);
  sqlite3_close_v2(db_);
}

void Db::check(int rc, const std::string &what) const {
  if (rc == SQLITE_OK || rc == SQLITE_ROW || rc == SQLITE_DONE)
    return;
  throw DbError(rc, what + ": " + sqlite3_errmsg(db_));
}

void Db::exec(const std::string &sql) {
  char *err = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errstr(rc);
    sqlite3_free(err);
    throw DbError(rc, "exec: " + msg);
  }
}

Stmt Db::prepare(const std::string &sql) {
  auto it = cache_.find(sql);
  if (it == cache_.end()) {
    sqlite3_stmt *s = nullptr;
    check(sqlite3_prepare_v3(db_, sql.c_str(), static_cast<int>(sql.size()),
                             SQLITE_PREPARE_PERSISTENT, &s, nullptr),
          "prepare: " + sql);
    it = cache_.emplace(sql, s).first;
  }
  return Stmt(*this, it->second);
}

Stmt Db::prepare_uncached(const std::string &sql) {
  sqlite3_stmt *s = nullptr;
  check(sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &s, nullptr),
        "prepare: " + sql.substr(0, 200));
  return Stmt(*this, s, true);
}

std::int64_t Db::changes() const { return sqlite3_changes64(db_); }
std::int64_t Db::last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }
std::string Db::error_message() const { return sqlite3_errmsg(db_); }

int latest_migration() {
  int v = 0;
  for (const auto &m : migrations())
    v = std::max(v, m.version);
  return v;
}

int migrate(Db &db) {
  db.exec("CREATE TABLE IF NOT EXISTS schema_migrations(version INTEGER PRIMARY KEY, "
          "name TEXT NOT NULL, applied_at_ms INTEGER NOT NULL)");
  int current = 0;
  {
    auto s = db.prepare("SELECT COALESCE(MAX(version), 0) FROM schema_migrations");
    if (s.step())
      current = static_cast<int>(s.i64(0));
  }
  if (current > latest_migration())
    throw DbError(0, "database schema version " + std::to_string(current) +
                         " is newer than this server (" + std::to_string(latest_migration()) + ")");
  for (const auto &m : migrations()) {
    if (m.version <= current)
      continue;
    db.exec("BEGIN IMMEDIATE");
    try {
      db.exec(m.sql);
      db.prepare("INSERT INTO schema_migrations(version, name, applied_at_ms) VALUES (?,?,?)")
          .bind(1, m.version)
          .bind(2, m.name)
          .bind(3, now_ms())
          .run();
      db.exec("COMMIT");
    } catch (...) {
      db.exec("ROLLBACK");
      throw;
    }
    current = m.version;
  }
  return current;
}

static std::string check_pragma(Db &db, const char *sql) {
  auto s = db.prepare(sql);
  std::string out;
  while (s.step()) {
    if (!out.empty())
      out += "; ";
    out += s.text(0);
  }
  return out;
}
std::string quick_check(Db &db) { return check_pragma(db, "PRAGMA quick_check"); }
std::string integrity_check(Db &db) { return check_pragma(db, "PRAGMA integrity_check"); }

ReaderPool::ReaderPool(std::string path, int size) : path_(std::move(path)) {
  for (int i = 0; i < size; ++i)
    idle_.push_back(std::make_unique<Db>(path_, OpenOptions{.read_only = true}));
}

ReaderPool::Lease ReaderPool::acquire() {
  {
    std::lock_guard lk(mu_);
    if (!idle_.empty()) {
      auto db = std::move(idle_.back());
      idle_.pop_back();
      return Lease(*this, std::move(db));
    }
  }
  // more borrowers than pooled connections: open another (returned to the pool afterwards)
  return Lease(*this, std::make_unique<Db>(path_, OpenOptions{.read_only = true}));
}

ReaderPool::Lease::~Lease() {
  if (!db_)
    return;
  std::lock_guard lk(pool_->mu_);
  pool_->idle_.push_back(std::move(db_));
}

} // namespace wb::store
