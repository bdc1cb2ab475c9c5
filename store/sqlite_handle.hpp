#pragma once
// A thin RAII layer over the SQLite C API: one connection, its prepared statements and
// IMMEDIATE transactions. Every failure throws sqlite::Error (a std::runtime_error) carrying
// SQLite's message, the result code, the statement text and the database path.
// Not thread-safe by itself: the owner (ResultsDb) serialises access with a mutex.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace dem::store::sqlite {

// A failed SQLite call. code(): the (extended) SQLite result code, e.g. 23 = SQLITE_AUTH.
class Error : public std::runtime_error {
 public:
  Error(const std::string& message, int code) : std::runtime_error(message), code_(code) {}
  int code() const { return code_; }
  int primary_code() const { return code_ & 0xff; }

 private:
  int code_;
};

enum class OpenMode { read_write_create, read_only };

// Column storage classes, as sqlite3_column_type reports them.
enum class ColumnType { integer, real, text, blob, null };

class Statement {
 public:
  // Prepares the first statement of sql; *tail (if given) receives the text after it.
  Statement(sqlite3* db, std::string_view sql, const std::string& db_path, std::string_view* tail = nullptr);
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Parameters are 1-based, as in SQLite. Text is copied (SQLITE_TRANSIENT).
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, double value);  // NaN is stored as NULL by SQLite
  Statement& bind(int index, std::string_view value);
  Statement& bind(int index, const char* value) { return bind(index, std::string_view(value)); }
  Statement& bind(int index, const std::string& value) { return bind(index, std::string_view(value)); }
  Statement& bind_null(int index);
  template <class T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind_null(index);
  }
  int parameter_count() const;

  // Advances one row: true when a row is available, false when the statement is done.
  bool step();
  // Steps to completion; throws if the statement returns a row (use step() for queries).
  void run();
  // Resets the statement and clears its bindings, ready to be executed again.
  void reset();

  int column_count() const;
  std::string column_name(int column) const;
  ColumnType column_type(int column) const;
  bool is_null(int column) const;
  std::int64_t column_int64(int column) const;
  double column_double(int column) const;
  std::string column_text(int column) const;
  std::string column_blob(int column) const;  // raw bytes
  std::optional<std::int64_t> column_optional_int64(int column) const;
  std::optional<double> column_optional_double(int column) const;
  std::optional<std::string> column_optional_text(int column) const;

  // True when the statement makes no direct change to the database file (sqlite3_stmt_readonly).
  bool read_only() const;
  const std::string& sql() const { return sql_; }
  sqlite3_stmt* raw() const { return stmt_; }

 private:
  [[noreturn]] void fail(int rc, std::string_view what) const;
  void check_bind(int rc, int index) const;

  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
  std::string db_path_;
};

class Connection {
 public:
  // Opens (read_write_create: creates if missing) the database file at path.
  Connection(const std::string& path, OpenMode mode);
  ~Connection();
  Connection(Connection&& other) noexcept;
  Connection& operator=(Connection&& other) noexcept;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // Runs one or more statements that return no rows of interest (DDL, PRAGMA settings).
  void exec(std::string_view sql);
  // Prepares the first statement of sql; *tail (if given) receives the text after it.
  Statement prepare(std::string_view sql, std::string_view* tail = nullptr) const;
  // Runs a statement returning a single text value (e.g. "PRAGMA journal_mode").
  std::optional<std::string> query_text(std::string_view sql) const;

  void set_busy_timeout_ms(int ms);
  std::int64_t last_insert_rowid() const;
  int changes() const;  // rows changed by the last INSERT/UPDATE/DELETE
  bool in_transaction() const;
  bool read_only() const { return mode_ == OpenMode::read_only; }
  const std::string& path() const { return path_; }
  sqlite3* raw() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
  OpenMode mode_ = OpenMode::read_write_create;
};

// BEGIN IMMEDIATE on construction (waits on the busy timeout for other writers),
// ROLLBACK on destruction unless commit() was called. Used for every write.
class Transaction {
 public:
  enum class Kind { immediate, deferred };  // deferred: a consistent read snapshot
  explicit Transaction(Connection& connection, Kind kind = Kind::immediate);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Connection* connection_;
  bool open_ = false;
};

}  // namespace dem::store::sqlite
