// Recordings in SQLite, the reader: validation of the file, the summary, the merged cursor.
// See recording.hpp; the schema it checks against is in sqlite_schema.hpp.
#include <sqlite3.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "fires/recording/recording.hpp"
#include "fires/runtime/clock.hpp"
#include "sqlite_schema.hpp"

namespace fs = std::filesystem;

namespace fires::recording {
using namespace detail;
namespace {

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

/// Kind for an SQLite result code met while reading.
Kind read_kind(int rc) {
  switch (rc & 0xff) {
    case SQLITE_NOTADB: return Kind::NotSqlite;
    case SQLITE_CORRUPT: return Kind::Corrupt;
    case SQLITE_CANTOPEN: return Kind::NotFound;
    default: return Kind::Corrupt;
  }
}

}  // namespace

double TopicSummary::rate_hz() const {
  if (messages < 2 || last_publish_ns <= first_publish_ns) return 0;
  return static_cast<double>(messages - 1) / runtime::ns_to_s(last_publish_ns - first_publish_ns);
}

double RecordingSummary::duration_s() const { return end_ns > start_ns ? runtime::ns_to_s(end_ns - start_ns) : 0; }

RecordingReader::RecordingReader(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw RecordingError(Kind::NotFound, path + ": no such file");
  if (fs::is_directory(path, ec)) throw RecordingError(Kind::NotSqlite, path + " is a directory, not a recording");
  const auto size = fs::file_size(path, ec);
  // Check the header before SQLite sees the file: it would read a truncated file as if its
  // missing tail were simply absent.
  {
    std::ifstream f(path, std::ios::binary);
    unsigned char h[100] = {};
    f.read(reinterpret_cast<char*>(h), sizeof h);
    const auto got = static_cast<std::size_t>(f.gcount());
    if (!f && got == 0 && size != 0) throw RecordingError(Kind::Io, path + ": cannot read the file");
    if (got < 16 || std::memcmp(h, "SQLite format 3", 16) != 0)
      throw RecordingError(Kind::NotSqlite, path + " is not a FIRES recording (not an SQLite database)");
    if (got < 100)
      throw RecordingError(Kind::Truncated,
                           path + " is truncated (" + std::to_string(size) + " bytes, shorter than an SQLite header)");
    const std::uint32_t ps = (std::uint32_t{h[16]} << 8) | h[17];
    const std::uint64_t page_size = ps == 1 ? 65536 : ps;
    const std::uint32_t pages = be32(h + 28);
    // The in-header page count is valid when the change counter matches "version-valid-for".
    // Not while a WAL is left beside the file: a writer killed during a checkpoint may have
    // written page 1 (with the new count) before the last pages; the WAL still holds them all
    // and SQLite reads through it.
    const auto wal_size = fs::file_size(path + "-wal", ec);
    const bool wal_left = !ec && wal_size > 0;
    if (!wal_left && be32(h + 24) == be32(h + 92) && pages > 0 && page_size * pages > size)
      throw RecordingError(Kind::Truncated, path + " is truncated: its header says " +
                                                std::to_string(page_size * pages) + " bytes but the file has " +
                                                std::to_string(size));
  }
  // Read-only; a leftover WAL (recorder killed) is read through, not modified.
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
    const std::string msg = sqlite_error(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw RecordingError(Kind::Io, path + ": cannot open (" + msg + ")");
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    sqlite3_stmt* raw = nullptr;
    int rc = sqlite3_prepare_v2(db_, "SELECT name FROM sqlite_master WHERE type='table'", -1, &raw, nullptr);
    Stmt tables{raw};
    if (rc != SQLITE_OK) throw RecordingError(read_kind(rc), path + " is damaged (SQLite: " + sqlite_error(db_) + ")");
    std::vector<std::string> names;
    while ((rc = sqlite3_step(tables)) == SQLITE_ROW) names.push_back(column_text(tables, 0));
    if (rc != SQLITE_DONE)
      throw RecordingError(read_kind(rc), path + " is damaged (SQLite: " + sqlite_error(db_) + ")");
    for (const std::string& t : schema_tables())
      if (std::find(names.begin(), names.end(), t) == names.end())
        throw RecordingError(Kind::NotRecording,
                             path + " is an SQLite database but not a FIRES recording (no '" + t + "' table)");
    const auto m = meta();
    const auto fmt = m.find("format");
    if (fmt == m.end())
      throw RecordingError(Kind::NotRecording, path + " is not a FIRES recording (no format in its meta table)");
    if (fmt->second != std::to_string(kFormatVersion))
      throw RecordingError(Kind::NotRecording, path + " has recording format " + fmt->second +
                                                   "; this build reads format " + std::to_string(kFormatVersion));
    Stmt st{prepare(db_, "SELECT id,name,type,schema_hash,schema,publisher,endpoint FROM topics ORDER BY id", path_,
                    Kind::Corrupt)};
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      TopicRow r;
      r.id = sqlite3_column_int(st, 0);
      r.decl.name = column_text(st, 1);
      r.decl.type = column_text(st, 2);
      r.decl.schema_hash = static_cast<std::uint64_t>(sqlite3_column_int64(st, 3));
      r.decl.schema = column_text(st, 4);
      r.decl.publisher = column_text(st, 5);
      r.decl.endpoint = column_text(st, 6);
      topics_.push_back(std::move(r));
    }
    if (rc != SQLITE_DONE)
      throw RecordingError(read_kind(rc), path + " is damaged (SQLite: " + sqlite_error(db_) + ")");
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

RecordingReader::~RecordingReader() { sqlite3_close(db_); }

const TopicRow* RecordingReader::find_topic(const std::string& name) const {
  for (const auto& t : topics_)
    if (t.decl.name == name) return &t;
  return nullptr;
}

std::map<std::string, std::string> RecordingReader::meta() const {
  std::map<std::string, std::string> out;
  Stmt st{prepare(db_, "SELECT key,value FROM meta", path_, Kind::Corrupt)};
  int rc;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) out[column_text(st, 0)] = column_text(st, 1);
  if (rc != SQLITE_DONE) throw RecordingError(read_kind(rc), path_ + " is damaged (SQLite: " + sqlite_error(db_) + ")");
  return out;
}

RecordingSummary RecordingReader::summarize() const {
  RecordingSummary s;
  s.path = path_;
  std::error_code ec;
  s.file_bytes = fs::file_size(path_, ec);
  if (const auto wal = fs::file_size(path_ + "-wal", ec); !ec) s.file_bytes += wal;
  s.meta = meta();
  s.closed_cleanly = s.meta.count("closed") && s.meta["closed"] == "1";
  std::map<int, TopicSummary> by_id;
  for (const auto& t : topics_) by_id[t.id].topic = t;
  auto damaged = [&](int rc) {
    return RecordingError(read_kind(rc), path_ + " is damaged (SQLite: " + sqlite_error(db_) + ")");
  };
  int rc;
  {
    // length(payload) reads the record header only, not the payload's overflow pages.
    Stmt st{
        prepare(db_,
                "SELECT topic_id, COUNT(*), SUM(length(payload)), MIN(publish_ns), MAX(publish_ns), MIN(receive_ns), "
                "MAX(receive_ns) FROM messages GROUP BY topic_id",
                path_, Kind::Corrupt)};
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      auto& t = by_id[sqlite3_column_int(st, 0)];
      t.messages = static_cast<std::uint64_t>(sqlite3_column_int64(st, 1));
      t.bytes = static_cast<std::uint64_t>(sqlite3_column_int64(st, 2));
      t.first_publish_ns = sqlite3_column_int64(st, 3);
      t.last_publish_ns = sqlite3_column_int64(st, 4);
      t.first_receive_ns = sqlite3_column_int64(st, 5);
      t.last_receive_ns = sqlite3_column_int64(st, 6);
    }
    if (rc != SQLITE_DONE) throw damaged(rc);
  }
  {
    // Sequence continuity per topic, in arrival order.
    Stmt st{prepare(db_,
                    "SELECT topic_id, MIN(CASE WHEN rn = 1 THEN seq END), MAX(CASE WHEN rl = 1 THEN seq END), "
                    "SUM(d > 1), SUM(CASE WHEN d > 1 THEN d - 1 ELSE 0 END), SUM(d < 1) FROM ("
                    " SELECT topic_id, seq, seq - LAG(seq) OVER w AS d, ROW_NUMBER() OVER w AS rn,"
                    " ROW_NUMBER() OVER (PARTITION BY topic_id ORDER BY id DESC) AS rl"
                    " FROM messages WINDOW w AS (PARTITION BY topic_id ORDER BY id)) GROUP BY topic_id",
                    path_, Kind::Corrupt)};
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      auto& t = by_id[sqlite3_column_int(st, 0)];
      t.first_seq = static_cast<std::uint64_t>(sqlite3_column_int64(st, 1));
      t.last_seq = static_cast<std::uint64_t>(sqlite3_column_int64(st, 2));
      t.gaps = static_cast<std::uint64_t>(sqlite3_column_int64(st, 3));
      t.missing = static_cast<std::uint64_t>(sqlite3_column_int64(st, 4));
      t.restarts = static_cast<std::uint64_t>(sqlite3_column_int64(st, 5));
    }
    if (rc != SQLITE_DONE) throw damaged(rc);
  }
  {
    Stmt st{prepare(db_, kSelectStats, path_, Kind::Corrupt)};
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      TopicCounters c;
      read_stats_row(st, c);
      by_id[sqlite3_column_int(st, 0)].recorder = c;
    }
    if (rc != SQLITE_DONE) throw damaged(rc);
  }
  bool any = false;
  for (auto& [id, t] : by_id) {
    if (t.topic.id == 0) {
      // Messages of a topic without a topics row: the file is inconsistent.
      throw RecordingError(Kind::Corrupt,
                           path_ + " is damaged (messages of an undeclared topic id " + std::to_string(id) + ")");
    }
    s.messages += t.messages;
    s.bytes += t.bytes;
    if (t.messages) {
      s.start_ns = any ? std::min(s.start_ns, t.first_publish_ns) : t.first_publish_ns;
      s.end_ns = any ? std::max(s.end_ns, t.last_publish_ns) : t.last_publish_ns;
      any = true;
    }
    s.topics.push_back(std::move(t));
  }
  return s;
}

std::optional<std::pair<std::int64_t, std::int64_t>> RecordingReader::time_range(
    const std::vector<int>& topic_ids) const {
  std::optional<std::pair<std::int64_t, std::int64_t>> r;
  Stmt lo{prepare(db_, "SELECT MIN(publish_ns) FROM messages WHERE topic_id=?", path_, Kind::Corrupt)};
  Stmt hi{prepare(db_, "SELECT MAX(publish_ns) FROM messages WHERE topic_id=?", path_, Kind::Corrupt)};
  for (int id : topic_ids) {
    sqlite3_bind_int(lo, 1, id);
    sqlite3_bind_int(hi, 1, id);
    int rc = sqlite3_step(lo);
    if (rc != SQLITE_ROW)
      throw RecordingError(read_kind(rc), path_ + " is damaged (SQLite: " + sqlite_error(db_) + ")");
    if (sqlite3_column_type(lo, 0) != SQLITE_NULL) {
      rc = sqlite3_step(hi);
      if (rc != SQLITE_ROW)
        throw RecordingError(read_kind(rc), path_ + " is damaged (SQLite: " + sqlite_error(db_) + ")");
      const std::int64_t a = sqlite3_column_int64(lo, 0), b = sqlite3_column_int64(hi, 0);
      r = r ? std::pair<std::int64_t, std::int64_t>{std::min(r->first, a), std::max(r->second, b)} : std::pair{a, b};
    }
    sqlite3_reset(lo);
    sqlite3_reset(hi);
  }
  return r;
}

std::uint64_t RecordingReader::count(const std::vector<int>& topic_ids, std::int64_t from_ns,
                                     std::int64_t to_ns) const {
  Stmt st{prepare(db_, "SELECT COUNT(*) FROM messages WHERE topic_id=? AND publish_ns>=? AND publish_ns<=?", path_,
                  Kind::Corrupt)};
  std::uint64_t n = 0;
  for (int id : topic_ids) {
    sqlite3_bind_int(st, 1, id);
    sqlite3_bind_int64(st, 2, from_ns);
    sqlite3_bind_int64(st, 3, to_ns);
    const int rc = sqlite3_step(st);
    if (rc != SQLITE_ROW)
      throw RecordingError(read_kind(rc), path_ + " is damaged (SQLite: " + sqlite_error(db_) + ")");
    n += static_cast<std::uint64_t>(sqlite3_column_int64(st, 0));
    sqlite3_reset(st);
  }
  return n;
}

std::string RecordingReader::integrity_problem() const {
  Stmt st{prepare(db_, "PRAGMA integrity_check(1)", path_, Kind::Corrupt)};
  const int rc = sqlite3_step(st);
  if (rc != SQLITE_ROW) return sqlite_error(db_);
  const auto r = column_text(st, 0);
  return r == "ok" ? "" : r;
}

RecordingReader::Cursor RecordingReader::read(const std::vector<int>& topic_ids, std::int64_t from_ns,
                                              std::int64_t to_ns) const {
  Cursor c;
  c.path_ = path_;
  c.db_ = db_;
  for (int id : topic_ids) {
    Cursor::Head h;
    h.topic = id;
    h.stmt = prepare(db_,
                     "SELECT seq,source_ns,publish_ns,receive_ns,envelope,payload FROM messages "
                     "WHERE topic_id=? AND publish_ns>=? AND publish_ns<=? ORDER BY publish_ns, id",
                     path_, Kind::Corrupt);
    sqlite3_bind_int(h.stmt, 1, id);
    sqlite3_bind_int64(h.stmt, 2, from_ns);
    sqlite3_bind_int64(h.stmt, 3, to_ns);
    c.heads_.push_back(h);
  }
  for (auto& h : c.heads_) c.step(h);
  return c;
}

RecordingReader::Cursor::~Cursor() {
  for (auto& h : heads_) sqlite3_finalize(h.stmt);
}

RecordingReader::Cursor::Cursor(Cursor&& o) noexcept
    : path_(std::move(o.path_)), db_(o.db_), heads_(std::move(o.heads_)), current_(o.current_) {
  o.heads_.clear();
}

RecordingReader::Cursor& RecordingReader::Cursor::operator=(Cursor&& o) noexcept {
  if (this != &o) {
    for (auto& h : heads_) sqlite3_finalize(h.stmt);
    path_ = std::move(o.path_);
    db_ = o.db_;
    heads_ = std::move(o.heads_);
    current_ = o.current_;
    o.heads_.clear();
  }
  return *this;
}

void RecordingReader::Cursor::step(Head& h) {
  const int rc = sqlite3_step(h.stmt);
  if (rc == SQLITE_ROW) {
    h.has_row = true;
  } else if (rc == SQLITE_DONE) {
    h.has_row = false;
  } else {
    h.has_row = false;
    throw RecordingError(read_kind(rc), path_ + " is damaged (SQLite: " + sqlite_error(db_) + ")");
  }
}

bool RecordingReader::Cursor::next(MessageView& out) {
  // The previous row stays valid until now; advance its statement only here.
  if (current_ >= 0) step(heads_[static_cast<std::size_t>(current_)]);
  current_ = -1;
  std::int64_t best = 0;
  for (std::size_t i = 0; i < heads_.size(); ++i) {
    if (!heads_[i].has_row) continue;
    const auto t = sqlite3_column_int64(heads_[i].stmt, 2);
    if (current_ < 0 || t < best) {
      best = t;
      current_ = static_cast<int>(i);
    }
  }
  if (current_ < 0) return false;
  auto* st = heads_[static_cast<std::size_t>(current_)].stmt;
  out.topic = heads_[static_cast<std::size_t>(current_)].topic;
  out.seq = static_cast<std::uint64_t>(sqlite3_column_int64(st, 0));
  out.source_ns = sqlite3_column_int64(st, 1);
  out.publish_ns = sqlite3_column_int64(st, 2);
  out.receive_ns = sqlite3_column_int64(st, 3);
  const auto* env = static_cast<const std::uint8_t*>(sqlite3_column_blob(st, 4));
  const auto env_size = static_cast<std::size_t>(sqlite3_column_bytes(st, 4));
  const auto* pay = static_cast<const std::uint8_t*>(sqlite3_column_blob(st, 5));
  const auto pay_size = static_cast<std::size_t>(sqlite3_column_bytes(st, 5));
  out.envelope = {env, env_size};
  out.payload = {pay, pay_size};
  return true;
}

}  // namespace fires::recording
