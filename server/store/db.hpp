#pragma once
// SQLite connections for the service: a thin RAII wrapper (connection, cached prepared
// statements, bound parameters) plus the settings every connection gets (WAL,
// synchronous=FULL, busy_timeout, foreign keys) and the numbered migrations applied at start.
// One writer connection per process (queue/writer.hpp), reader connections for queries
// (ReaderPool); never share a connection between threads at the same time, never across fork().
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace wb::store {

class DbError : public std::runtime_error {
public:
  DbError(int code, const std::string &what) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }
  bool busy() const; // SQLITE_BUSY or SQLITE_LOCKED

private:
  int code_;
};

class Db;

// A prepared statement borrowed from the connection's cache; reset and unbound on destruction.
class Stmt {
public:
  Stmt(Db &db, sqlite3_stmt *s, bool owned = false) : db_(&db), s_(s), owned_(owned) {}
  Stmt(const Stmt &) = delete;
  Stmt &operator=(const Stmt &) = delete;
  Stmt(Stmt &&o) noexcept : db_(o.db_), s_(o.s_), owned_(o.owned_) { o.s_ = nullptr; }
  ~Stmt();

  // bind by 1-based index
  Stmt &bind(int i, std::int64_t v);
  Stmt &bind(int i, int v) { return bind(i, static_cast<std::int64_t>(v)); }
  Stmt &bind(int i, double v);
  Stmt &bind(int i, const std::string &v);
  Stmt &bind(int i, const char *v) { return bind(i, std::string(v)); }
  Stmt &bind_blob(int i, const std::string &bytes);
  Stmt &bind_null(int i);
  template <class T> Stmt &bind(int i, const std::optional<T> &v) {
    return v ? bind(i, *v) : bind_null(i);
  }

  bool step(); // true while a row is available; throws DbError
  void run();  // step to completion
  std::int64_t i64(int col) const;
  double real(int col) const;
  std::string text(int col) const; // "" when NULL
  std::optional<std::string> opt_text(int col) const;
  std::optional<std::int64_t> opt_i64(int col) const;
  bool is_null(int col) const;
  int columns() const;
  std::string column_name(int col) const;

private:
  Db *db_;
  sqlite3_stmt *s_;
  bool owned_ = false; // finalized on destruction (not from the cache)
};

struct OpenOptions {
  bool read_only = false;
  int busy_timeout_ms = 10000;
};

class Db {
public:
  Db(const std::string &path, const OpenOptions &opt = {});
  ~Db();
  Db(const Db &) = delete;
  Db &operator=(const Db &) = delete;

  void exec(const std::string &sql);             // one or more statements, no results
  Stmt prepare(const std::string &sql);          // cached by SQL text: fixed SQL only
  Stmt prepare_uncached(const std::string &sql); // SQL built per request: finalized after use
  std::int64_t changes() const;
  std::int64_t last_insert_rowid() const;
  std::string error_message() const;
  sqlite3 *handle() { return db_; }

  // throws DbError when rc is not OK/ROW/DONE
  void check(int rc, const std::string &what) const;

private:
  sqlite3 *db_ = nullptr;
  std::unordered_map<std::string, sqlite3_stmt *> cache_;
};

// Applies every embedded migration (server/store/migrations/NNN_*.sql) whose number is above
// the database's schema_migrations version, each in its own IMMEDIATE transaction. Returns
// the version after migration. Refuses a database newer than this binary.
int migrate(Db &db);
int latest_migration();

// PRAGMA quick_check / integrity_check; returns "ok" or the first problems
std::string quick_check(Db &db);
std::string integrity_check(Db &db);

// Read-only connections handed out one per borrower.
class ReaderPool {
public:
  ReaderPool(std::string path, int size);
  class Lease {
  public:
    Lease(ReaderPool &p, std::unique_ptr<Db> db) : pool_(&p), db_(std::move(db)) {}
    Lease(Lease &&) = default;
    ~Lease();
    Db &operator*() { return *db_; }
    Db *operator->() { return db_.get(); }

  private:
    ReaderPool *pool_;
    std::unique_ptr<Db> db_;
  };
  Lease acquire();

private:
  std::string path_;
  std::mutex mu_;
  std::vector<std::unique_ptr<Db>> idle_;
};

std::int64_t now_ms(); // wall clock, ms since the Unix epoch

} // namespace wb::store
