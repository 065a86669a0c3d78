// The recording library's SQLite side shared by the writer and the reader: the schema (written
// here once: the writer creates it, the reader checks a file against its tables) and the small
// SQLite wrappers both use. Private to graph/recording/src.
#pragma once

#include <sqlite3.h>

#include <string>
#include <vector>

#include "fires/recording/recording.hpp"

namespace fires::recording::detail {

using Kind = RecordingError::Kind;

inline constexpr const char* kSchema = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE topics(
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  type TEXT NOT NULL,
  schema_hash INTEGER NOT NULL,
  schema TEXT NOT NULL,
  publisher TEXT NOT NULL,
  endpoint TEXT NOT NULL);
CREATE TABLE messages(
  id INTEGER PRIMARY KEY,
  topic_id INTEGER NOT NULL REFERENCES topics(id),
  seq INTEGER NOT NULL,
  source_ns INTEGER NOT NULL,
  publish_ns INTEGER NOT NULL,
  receive_ns INTEGER NOT NULL,
  envelope BLOB NOT NULL,
  payload BLOB NOT NULL);
CREATE INDEX messages_topic_time ON messages(topic_id, publish_ns);
CREATE TABLE stats(
  topic_id INTEGER PRIMARY KEY REFERENCES topics(id),
  stored INTEGER NOT NULL,
  stored_bytes INTEGER NOT NULL,
  lost INTEGER NOT NULL,
  overflow INTEGER NOT NULL,
  rejected INTEGER NOT NULL,
  published INTEGER,
  updated_ns INTEGER NOT NULL);
)sql";

/// The tables kSchema creates, in its order (a file is a recording when it has all of them).
inline std::vector<std::string> schema_tables() {
  std::vector<std::string> names;
  const std::string schema = kSchema, key = "CREATE TABLE ";
  for (auto at = schema.find(key); at != std::string::npos; at = schema.find(key, at)) {
    at += key.size();
    names.push_back(schema.substr(at, schema.find('(', at) - at));
  }
  return names;
}

inline std::string sqlite_error(sqlite3* db) { return db ? sqlite3_errmsg(db) : "out of memory"; }

/// Runs SQL without results; throws RecordingError(kind) naming the file.
inline void exec(sqlite3* db, const char* sql, const std::string& path, Kind kind = Kind::Io) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : sqlite_error(db);
    sqlite3_free(err);
    throw RecordingError(kind, path + ": " + msg);
  }
}

inline sqlite3_stmt* prepare(sqlite3* db, const char* sql, const std::string& path, Kind kind = Kind::Io) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &st, nullptr) != SQLITE_OK)
    throw RecordingError(kind, path + ": " + sqlite_error(db));
  return st;
}

/// Statement owned for one scope.
struct Stmt {
  sqlite3_stmt* s = nullptr;
  ~Stmt() { sqlite3_finalize(s); }
  operator sqlite3_stmt*() const { return s; }
};

inline std::string column_text(sqlite3_stmt* st, int i) {
  const auto* p = sqlite3_column_text(st, i);
  return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(st, i))) : "";
}

/// The stats table's rows, and the counters of one of them (`published` stays unknown when NULL).
inline constexpr const char* kSelectStats =
    "SELECT topic_id,stored,stored_bytes,lost,overflow,rejected,published FROM stats";
inline void read_stats_row(sqlite3_stmt* st, TopicCounters& c) {
  const auto u64 = [st](int i) { return static_cast<std::uint64_t>(sqlite3_column_int64(st, i)); };
  c.stored = u64(1);
  c.stored_bytes = u64(2);
  c.lost = u64(3);
  c.overflow = u64(4);
  c.rejected = u64(5);
  if (sqlite3_column_type(st, 6) != SQLITE_NULL) c.published = u64(6);
}

}  // namespace fires::recording::detail
