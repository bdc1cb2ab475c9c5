#include "store/sqlite_handle.hpp"

#include <cstdio>
#include <filesystem>

#include <sqlite3.h>

#include <stdexcept>
#include <utility>

namespace dem::store::sqlite {

namespace {

std::string error_message(sqlite3* db, int rc, std::string_view what, std::string_view sql, const std::string& path) {
  std::string msg = "SQLite error while " + std::string(what) + ": ";
  msg += db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  msg += " (";
  msg += sqlite3_errstr(rc);
  msg += ", code " + std::to_string(rc) + ")";
  if (!sql.empty()) msg += "; statement: " + std::string(sql);
  msg += "; database: " + path;
  return msg;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Statement

Statement::Statement(sqlite3* db, std::string_view sql, const std::string& db_path, std::string_view* tail)
    : db_(db), sql_(sql), db_path_(db_path) {
  const char* rest = nullptr;
  const int rc = sqlite3_prepare_v2(db_, sql_.data(), static_cast<int>(sql_.size()), &stmt_, &rest);
  if (rc != SQLITE_OK) {
    const int code = sqlite3_extended_errcode(db_);
    const std::string msg = error_message(db_, rc, "preparing", sql_, db_path_);
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
    throw Error(msg, code);
  }
  if (!stmt_) throw Error("SQLite: empty statement; statement: " + sql_ + "; database: " + db_path_, SQLITE_MISUSE);
  if (tail) *tail = sql.substr(static_cast<std::size_t>(rest - sql_.data()));
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_),
      stmt_(std::exchange(other.stmt_, nullptr)),
      sql_(std::move(other.sql_)),
      db_path_(std::move(other.db_path_)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    db_ = other.db_;
    stmt_ = std::exchange(other.stmt_, nullptr);
    sql_ = std::move(other.sql_);
    db_path_ = std::move(other.db_path_);
  }
  return *this;
}

void Statement::fail(int rc, std::string_view what) const {
  throw Error(error_message(db_, rc, what, sql_, db_path_), rc);
}

void Statement::check_bind(int rc, int index) const {
  if (rc != SQLITE_OK) fail(rc, "binding parameter " + std::to_string(index));
}

Statement& Statement::bind(int index, std::int64_t value) {
  check_bind(sqlite3_bind_int64(stmt_, index, static_cast<sqlite3_int64>(value)), index);
  return *this;
}

Statement& Statement::bind(int index, double value) {
  check_bind(sqlite3_bind_double(stmt_, index, value), index);
  return *this;
}

Statement& Statement::bind(int index, std::string_view value) {
  check_bind(sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT, SQLITE_UTF8), index);
  return *this;
}

Statement& Statement::bind_null(int index) {
  check_bind(sqlite3_bind_null(stmt_, index), index);
  return *this;
}

int Statement::parameter_count() const { return sqlite3_bind_parameter_count(stmt_); }

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  // Leave the statement reusable; the error text is read before the reset can change it.
  const std::string msg = error_message(db_, rc, "executing", sql_, db_path_);
  sqlite3_reset(stmt_);
  throw Error(msg, rc);
}

void Statement::run() {
  if (step()) {
    sqlite3_reset(stmt_);
    throw Error(
        "SQLite: statement returned rows where none were expected; statement: " + sql_ + "; database: " + db_path_,
        SQLITE_MISUSE);
  }
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

int Statement::column_count() const { return sqlite3_column_count(stmt_); }

std::string Statement::column_name(int column) const {
  const char* name = sqlite3_column_name(stmt_, column);
  return name ? name : "";
}

ColumnType Statement::column_type(int column) const {
  switch (sqlite3_column_type(stmt_, column)) {
    case SQLITE_INTEGER: return ColumnType::integer;
    case SQLITE_FLOAT: return ColumnType::real;
    case SQLITE_TEXT: return ColumnType::text;
    case SQLITE_BLOB: return ColumnType::blob;
    default: return ColumnType::null;
  }
}

bool Statement::is_null(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }

std::int64_t Statement::column_int64(int column) const { return sqlite3_column_int64(stmt_, column); }

double Statement::column_double(int column) const { return sqlite3_column_double(stmt_, column); }

std::string Statement::column_text(int column) const {
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
  if (!text) return {};
  return std::string(text, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)));
}

std::string Statement::column_blob(int column) const {
  const auto* data = static_cast<const char*>(sqlite3_column_blob(stmt_, column));
  if (!data) return {};
  return std::string(data, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)));
}

std::optional<std::int64_t> Statement::column_optional_int64(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_int64(column);
}

std::optional<double> Statement::column_optional_double(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_double(column);
}

std::optional<std::string> Statement::column_optional_text(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_text(column);
}

bool Statement::read_only() const { return sqlite3_stmt_readonly(stmt_) != 0; }

// ---------------------------------------------------------------------------------------------
// Connection

namespace {

// A file: URI for path (RFC 3986 escapes for the characters a URI path cannot hold).
std::string file_uri(const std::string& path, const char* query) {
  std::string uri = "file:";
  for (const unsigned char ch : path) {
    if (ch == '%' || ch == '?' || ch == '#' || ch < 0x20 || ch >= 0x7f) {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", ch);
      uri += hex;
    } else {
      uri += static_cast<char>(ch);
    }
  }
  return uri + "?" + query;
}

}  // namespace

Connection::Connection(const std::string& path, OpenMode mode) : path_(path), mode_(mode) {
  int flags = (mode == OpenMode::read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) |
              SQLITE_OPEN_NOMUTEX;  // the owner serialises access
  // Read-only, with no write-ahead log beside it (nobody has the database open for writing): read
  // it as immutable, so that reading creates no -wal or -shm file and works in a read-only folder.
  // With a log present a writer may be at work: a plain read-only open, which reads the log.
  std::string name = path;
  if (mode == OpenMode::read_only && !std::filesystem::exists(path + "-wal")) {
    name = file_uri(path, "immutable=1");
    flags |= SQLITE_OPEN_URI;
  }
  const int rc = sqlite3_open_v2(name.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = error_message(db_, rc, "opening the database", {}, path_);
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw Error(msg, rc);
  }
  sqlite3_extended_result_codes(db_, 1);
}

Connection::~Connection() { sqlite3_close_v2(db_); }

Connection::Connection(Connection&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)), path_(std::move(other.path_)), mode_(other.mode_) {}

Connection& Connection::operator=(Connection&& other) noexcept {
  if (this != &other) {
    sqlite3_close_v2(db_);
    db_ = std::exchange(other.db_, nullptr);
    path_ = std::move(other.path_);
    mode_ = other.mode_;
  }
  return *this;
}

void Connection::exec(std::string_view sql) {
  const std::string text(sql);
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string msg = "SQLite error while executing: ";
    msg += err ? err : sqlite3_errstr(rc);
    msg += " (" + std::string(sqlite3_errstr(rc)) + ", code " + std::to_string(rc) + "); statement: " + text +
           "; database: " + path_;
    sqlite3_free(err);
    throw Error(msg, rc);
  }
}

Statement Connection::prepare(std::string_view sql, std::string_view* tail) const {
  return Statement(db_, sql, path_, tail);
}

std::optional<std::string> Connection::query_text(std::string_view sql) const {
  Statement st = prepare(sql);
  if (!st.step()) return std::nullopt;
  return st.column_optional_text(0);
}

void Connection::set_busy_timeout_ms(int ms) { sqlite3_busy_timeout(db_, ms); }

std::int64_t Connection::last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }

int Connection::changes() const { return sqlite3_changes(db_); }

bool Connection::in_transaction() const { return sqlite3_get_autocommit(db_) == 0; }

// ---------------------------------------------------------------------------------------------
// Transaction

Transaction::Transaction(Connection& connection, Kind kind) : connection_(&connection) {
  connection_->exec(kind == Kind::immediate ? "BEGIN IMMEDIATE" : "BEGIN DEFERRED");
  open_ = true;
}

Transaction::~Transaction() {
  if (open_ && connection_->in_transaction()) {
    // Never throws: a failed rollback leaves the journal for SQLite to roll back on next open.
    sqlite3_exec(connection_->raw(), "ROLLBACK", nullptr, nullptr, nullptr);
  }
}

void Transaction::commit() {
  connection_->exec("COMMIT");
  open_ = false;
}

}  // namespace dem::store::sqlite
