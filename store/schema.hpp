#pragma once
// The results database schema: the version 1 DDL, the migrations to the current version 5, and
// the version check run on every open. The version lives in schema_info('schema_version').
#include <string_view>

#include "store/sqlite_handle.hpp"

namespace dem::store {

inline constexpr int kCurrentSchemaVersion = 5;

// The DDL of schema version 1 (a new database starts from it and is migrated), for tests.
std::string_view schema_v1_sql();

// Throws when the file holds tables but no schema_info (an SQLite file of something else);
// run before anything changes the file, e.g. its journal mode.
void require_results_database_or_empty(const sqlite::Connection& connection);

// Read-write open: creates the schema in an empty database (one IMMEDIATE transaction, so two
// processes creating the same file at once end with one schema), applies migrations from older
// versions, and returns the resulting version. Throws std::runtime_error naming both versions
// when the file was written by a newer schema, and when the file holds tables but no schema_info.
int ensure_schema(sqlite::Connection& connection);

// Read-only open: returns the stored version; throws when it is missing, newer than this code,
// or older (migrations need a read-write open).
int check_schema(const sqlite::Connection& connection);

}  // namespace dem::store
