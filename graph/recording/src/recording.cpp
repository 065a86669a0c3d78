// Recordings in SQLite: the writer (queue, batched WAL transactions, background checkpoints)
// and the reader (validation, summary, merged cursor). See recording.hpp.
#include "fires/recording/recording.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "fires/runtime/clock.hpp"

namespace fs = std::filesystem;

namespace fires::recording {
namespace {

using Kind = RecordingError::Kind;

constexpr int kPageSize = 65536;
// Inline catch-up (see AsyncRecordingWriter::commit): only when the WAL is big and the
// checkpointer is nearly done, so the extra stall is short and the next transaction can
// restart the WAL from its beginning.
constexpr std::int64_t kWalSoftFrames = 1024;  // 64 MiB
constexpr std::int64_t kWalCatchUpFrames = 256;

const char* kSchema = R"sql(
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

std::string sqlite_error(sqlite3* db) { return db ? sqlite3_errmsg(db) : "out of memory"; }

/// Runs SQL without results; throws RecordingError(kind) naming the file.
void exec(sqlite3* db, const char* sql, const std::string& path, Kind kind = Kind::Io) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : sqlite_error(db);
    sqlite3_free(err);
    throw RecordingError(kind, path + ": " + msg);
  }
}

sqlite3_stmt* prepare(sqlite3* db, const char* sql, const std::string& path, Kind kind = Kind::Io) {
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

std::string column_text(sqlite3_stmt* st, int i) {
  const auto* p = sqlite3_column_text(st, i);
  return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(st, i))) : "";
}

int wal_hook(void* self, sqlite3*, const char*, int frames) {
  static_cast<std::atomic<std::int64_t>*>(self)->store(frames);
  return SQLITE_OK;
}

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

// ---- writer -----------------------------------------------------------------------------

AsyncRecordingWriter::AsyncRecordingWriter(const std::string& path, const WriterOptions& opts)
    : path_(path), opts_(opts) {
  std::error_code ec;
  if (fs::exists(path, ec)) {
    if (!opts.overwrite) throw RecordingError(Kind::Exists, path + " already exists (pass --overwrite to replace it)");
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path + suffix, ec);
  }
  const auto dir = fs::path(path).parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec))
    throw RecordingError(Kind::Io, "cannot create " + path + ": the directory " + dir.string() + " does not exist");
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr) !=
      SQLITE_OK) {
    const std::string msg = sqlite_error(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw RecordingError(Kind::Io, "cannot create " + path + ": " + msg);
  }
  try {
    sqlite3_busy_timeout(db_, 10000);
    // Large pages: a 300 KB frame takes 5 overflow pages instead of 75 (3x faster inserts).
    exec(db_, "PRAGMA page_size=65536", path_);
    exec(db_, "PRAGMA journal_mode=WAL", path_);
    exec(db_, "PRAGMA synchronous=NORMAL", path_);
    exec(db_, "PRAGMA wal_autocheckpoint=0", path_);  // the checkpointer thread does it
    exec(db_, "BEGIN", path_);
    exec(db_, kSchema, path_);
    exec(db_, ("INSERT INTO meta VALUES('format','" + std::to_string(kFormatVersion) + "'),('closed','0')").c_str(),
         path_);
    exec(db_, "COMMIT", path_);
    {
      // Check that WAL mode took (it cannot on some file systems).
      Stmt st{prepare(db_, "PRAGMA journal_mode", path_)};
      if (sqlite3_step(st) != SQLITE_ROW || column_text(st, 0) != "wal")
        throw RecordingError(Kind::Io, path_ + ": the file system does not support SQLite's WAL mode");
    }
    insert_ = prepare(db_,
                      "INSERT INTO messages(topic_id,seq,source_ns,publish_ns,receive_ns,envelope,payload) "
                      "VALUES(?,?,?,?,?,?,?)",
                      path_);
  } catch (...) {
    sqlite3_finalize(insert_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
  sqlite3_wal_hook(db_, wal_hook, &wal_frames_);
  writer_ = std::thread([this] { run(); });
  checkpoint_thread_ = std::thread([this] { checkpointer(); });
}

AsyncRecordingWriter::~AsyncRecordingWriter() {
  if (!finished_) {
    try {
      finish();
    } catch (...) {
    }
  }
}

void AsyncRecordingWriter::set_meta(const std::string& key, const std::string& value) {
  std::lock_guard lk(mu_);
  meta_dirty_[key] = value;
}

int AsyncRecordingWriter::add_topic(const TopicDecl& t) {
  std::lock_guard lk(mu_);
  topics_.push_back(t);
  counters_.emplace_back();
  published_known_.push_back(true);
  const int id = static_cast<int>(topics_.size());
  topic_dirty_.push_back(id);
  counters_dirty_ = true;
  return id;
}

void AsyncRecordingWriter::update_topic(int topic, const TopicDecl& t) {
  std::lock_guard lk(mu_);
  if (topic < 1 || topic > static_cast<int>(topics_.size())) return;
  topics_[static_cast<std::size_t>(topic - 1)] = t;
  topic_dirty_.push_back(topic);
}

bool AsyncRecordingWriter::push(PendingMessage&& m) {
  const std::size_t size = m.payload.size() + m.envelope.size();
  {
    std::lock_guard lk(mu_);
    if (m.topic < 1 || m.topic > static_cast<int>(counters_.size())) return false;
    auto& c = counters_[static_cast<std::size_t>(m.topic - 1)];
    // One message larger than the whole queue still gets in when the queue is empty.
    if (failed_ || finishing_ || (queued_bytes_ + size > opts_.max_queue_bytes && queued_bytes_ > 0)) {
      ++c.overflow;
      ++progress_.overflow;
      counters_dirty_ = true;
      return false;
    }
    queued_bytes_ += size;
    progress_.max_queued_bytes = std::max(progress_.max_queued_bytes, queued_bytes_);
    queue_.push_back(std::move(m));
  }
  cv_.notify_one();
  return true;
}

void AsyncRecordingWriter::note_lost(int topic, std::uint64_t n) {
  std::lock_guard lk(mu_);
  if (topic < 1 || topic > static_cast<int>(counters_.size()) || n == 0) return;
  counters_[static_cast<std::size_t>(topic - 1)].lost += n;
  progress_.lost += n;
  counters_dirty_ = true;
}

void AsyncRecordingWriter::note_rejected(int topic, std::uint64_t n) {
  std::lock_guard lk(mu_);
  if (topic < 1 || topic > static_cast<int>(counters_.size())) return;
  counters_[static_cast<std::size_t>(topic - 1)].rejected += n;
  progress_.rejected += n;
  counters_dirty_ = true;
}

void AsyncRecordingWriter::note_published(int topic, std::uint64_t n) {
  std::lock_guard lk(mu_);
  if (topic < 1 || topic > static_cast<int>(counters_.size())) return;
  const auto i = static_cast<std::size_t>(topic - 1);
  if (published_known_[i]) counters_[i].published = counters_[i].published.value_or(0) + n;
  counters_dirty_ = true;
}

void AsyncRecordingWriter::note_published_unknown(int topic) {
  std::lock_guard lk(mu_);
  if (topic < 1 || topic > static_cast<int>(counters_.size())) return;
  const auto i = static_cast<std::size_t>(topic - 1);
  published_known_[i] = false;
  counters_[i].published.reset();
  counters_dirty_ = true;
}

std::string AsyncRecordingWriter::error() const {
  std::lock_guard lk(mu_);
  return error_;
}

WriterProgress AsyncRecordingWriter::progress() const {
  std::lock_guard lk(mu_);
  auto p = progress_;
  p.queued = queue_.size();
  p.queued_bytes = queued_bytes_;
  p.wal_backlog_pages = std::max<std::int64_t>(0, wal_frames_.load() - backfilled_.load());
  return p;
}

std::map<std::string, TopicCounters> AsyncRecordingWriter::counters() const {
  std::lock_guard lk(mu_);
  std::map<std::string, TopicCounters> out;
  for (std::size_t i = 0; i < topics_.size(); ++i) out[topics_[i].name] = counters_[i];
  return out;
}

void AsyncRecordingWriter::fail(const std::string& sentence) {
  if (in_tx_) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    in_tx_ = false;
  }
  std::lock_guard lk(mu_);
  if (error_.empty()) error_ = sentence;
  failed_ = true;
  // What the rolled-back batch held is not in the file: count it as dropped by the recorder.
  for (std::size_t i = 0; i < tx_stored_.size(); ++i) {
    counters_[i].stored -= tx_stored_[i];
    counters_[i].stored_bytes -= tx_bytes_[i];
    counters_[i].overflow += tx_stored_[i];
    progress_.stored -= tx_stored_[i];
    progress_.stored_bytes -= tx_bytes_[i];
    progress_.overflow += tx_stored_[i];
    tx_stored_[i] = tx_bytes_[i] = 0;
  }
}

void AsyncRecordingWriter::commit(bool final) {
  // Snapshot what the producer changed since the last commit.
  std::vector<std::pair<int, TopicDecl>> topics;
  std::vector<std::pair<int, TopicCounters>> counts;
  std::map<std::string, std::string> meta;
  {
    std::lock_guard lk(mu_);
    for (int id : topic_dirty_) topics.emplace_back(id, topics_[static_cast<std::size_t>(id - 1)]);
    topic_dirty_.clear();
    meta.swap(meta_dirty_);
    if (counters_dirty_ || in_tx_ || final)
      for (std::size_t i = 0; i < counters_.size(); ++i) counts.emplace_back(static_cast<int>(i + 1), counters_[i]);
    counters_dirty_ = false;
  }
  if (final) {
    meta["closed"] = "1";
    meta["closed_ns"] = std::to_string(runtime::now_ns());
  }
  if (!in_tx_ && topics.empty() && counts.empty() && meta.empty()) return;
  if (!in_tx_) {
    exec(db_, "BEGIN", path_);
    in_tx_ = true;
  }
  if (!topics.empty()) {
    Stmt st{prepare(
        db_, "INSERT OR REPLACE INTO topics(id,name,type,schema_hash,schema,publisher,endpoint) VALUES(?,?,?,?,?,?,?)",
        path_)};
    for (const auto& [id, t] : topics) {
      sqlite3_bind_int(st, 1, id);
      sqlite3_bind_text(st, 2, t.name.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(st, 3, t.type.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_int64(st, 4, static_cast<sqlite3_int64>(t.schema_hash));
      sqlite3_bind_text(st, 5, t.schema.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(st, 6, t.publisher.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(st, 7, t.endpoint.c_str(), -1, SQLITE_TRANSIENT);
      if (sqlite3_step(st) != SQLITE_DONE) throw RecordingError(Kind::Io, path_ + ": " + sqlite_error(db_));
      sqlite3_reset(st);
    }
  }
  if (!counts.empty()) {
    Stmt st{prepare(
        db_,
        "INSERT OR REPLACE INTO stats(topic_id,stored,stored_bytes,lost,overflow,rejected,published,updated_ns) "
        "VALUES(?,?,?,?,?,?,?,?)",
        path_)};
    const auto now = runtime::now_ns();
    for (const auto& [id, c] : counts) {
      sqlite3_bind_int(st, 1, id);
      sqlite3_bind_int64(st, 2, static_cast<sqlite3_int64>(c.stored));
      sqlite3_bind_int64(st, 3, static_cast<sqlite3_int64>(c.stored_bytes));
      sqlite3_bind_int64(st, 4, static_cast<sqlite3_int64>(c.lost));
      sqlite3_bind_int64(st, 5, static_cast<sqlite3_int64>(c.overflow));
      sqlite3_bind_int64(st, 6, static_cast<sqlite3_int64>(c.rejected));
      if (c.published)
        sqlite3_bind_int64(st, 7, static_cast<sqlite3_int64>(*c.published));
      else
        sqlite3_bind_null(st, 7);
      sqlite3_bind_int64(st, 8, now);
      if (sqlite3_step(st) != SQLITE_DONE) throw RecordingError(Kind::Io, path_ + ": " + sqlite_error(db_));
      sqlite3_reset(st);
    }
  }
  if (!meta.empty()) {
    Stmt st{prepare(db_, "INSERT OR REPLACE INTO meta(key,value) VALUES(?,?)", path_)};
    for (const auto& [k, v] : meta) {
      sqlite3_bind_text(st, 1, k.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(st, 2, v.c_str(), -1, SQLITE_TRANSIENT);
      if (sqlite3_step(st) != SQLITE_DONE) throw RecordingError(Kind::Io, path_ + ": " + sqlite_error(db_));
      sqlite3_reset(st);
    }
  }
  const auto t0 = runtime::now_ns();
  exec(db_, "COMMIT", path_);
  in_tx_ = false;
  {
    std::lock_guard lk(mu_);
    std::fill(tx_stored_.begin(), tx_stored_.end(), 0);
    std::fill(tx_bytes_.begin(), tx_bytes_.end(), 0);
  }
  // A WAL that grew large is restarted from its start by the next transaction only once every
  // frame has been checkpointed; when the checkpointer is nearly there, finish the job here
  // (a short stall) rather than letting the WAL grow without bound.
  const auto frames = wal_frames_.load();
  if (!final && frames > kWalSoftFrames && frames - backfilled_.load() < kWalCatchUpFrames) {
    int log = 0, done = 0;
    if (sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_PASSIVE, &log, &done) == SQLITE_OK && log == done)
      backfilled_ = done;
  }
  std::lock_guard lk(mu_);
  ++progress_.commits;
  progress_.max_commit_s = std::max(progress_.max_commit_s, runtime::ns_to_s(runtime::now_ns() - t0));
}

void AsyncRecordingWriter::run() {
  const auto interval = runtime::s_to_ns(opts_.commit_interval_s);
  std::int64_t tx_start = 0;
  std::deque<PendingMessage> batch;
  auto count_as_overflow = [&] {
    std::lock_guard lk(mu_);
    for (const auto& m : batch) {
      ++counters_[static_cast<std::size_t>(m.topic - 1)].overflow;
      ++progress_.overflow;
      queued_bytes_ -= m.payload.size() + m.envelope.size();
    }
    batch.clear();
  };
  for (;;) {
    bool finishing = false;
    {
      std::unique_lock lk(mu_);
      if (in_tx_) {
        // A batch is open: commit it by its deadline even when nothing else arrives.
        const auto left = std::max<std::int64_t>(0, tx_start + interval - runtime::now_ns());
        cv_.wait_for(lk, std::chrono::nanoseconds(left), [&] { return !queue_.empty() || finishing_; });
      } else {
        // Idle: bookkeeping-only changes (drop counts...) are committed within a few intervals.
        cv_.wait_for(lk, std::chrono::nanoseconds(4 * interval), [&] { return !queue_.empty() || finishing_; });
      }
      batch.swap(queue_);
      finishing = finishing_;
    }
    if (failed_) {
      count_as_overflow();
      if (finishing) return;
      continue;
    }
    try {
      while (!batch.empty()) {
        if (!in_tx_) {
          exec(db_, "BEGIN", path_);
          in_tx_ = true;
          tx_start = runtime::now_ns();
        }
        auto& m = batch.front();
        sqlite3_bind_int(insert_, 1, m.topic);
        sqlite3_bind_int64(insert_, 2, static_cast<sqlite3_int64>(m.seq));
        sqlite3_bind_int64(insert_, 3, m.source_ns);
        sqlite3_bind_int64(insert_, 4, m.publish_ns);
        sqlite3_bind_int64(insert_, 5, m.receive_ns);
        sqlite3_bind_blob(insert_, 6, m.envelope.data(), static_cast<int>(m.envelope.size()), SQLITE_STATIC);
        sqlite3_bind_blob(insert_, 7, m.payload.data(), static_cast<int>(m.payload.size()), SQLITE_STATIC);
        const int rc = sqlite3_step(insert_);
        sqlite3_reset(insert_);
        sqlite3_clear_bindings(insert_);
        if (rc != SQLITE_DONE) throw RecordingError(Kind::Io, path_ + ": " + sqlite_error(db_));
        {
          std::lock_guard lk(mu_);
          const auto i = static_cast<std::size_t>(m.topic - 1);
          ++counters_[i].stored;
          counters_[i].stored_bytes += m.payload.size();
          if (tx_stored_.size() <= i) tx_stored_.resize(i + 1), tx_bytes_.resize(i + 1);
          ++tx_stored_[i];
          tx_bytes_[i] += m.payload.size();
          ++progress_.stored;
          progress_.stored_bytes += m.payload.size();
          queued_bytes_ -= m.payload.size() + m.envelope.size();
        }
        batch.pop_front();
        if (runtime::now_ns() - tx_start >= interval) commit(false);
      }
      if (!in_tx_ || runtime::now_ns() - tx_start >= interval) commit(false);
      if (finishing) {
        std::lock_guard lk(mu_);
        if (!queue_.empty()) continue;
      }
      if (finishing) {
        commit(true);
        return;
      }
    } catch (const std::exception& e) {
      fail(e.what());
      count_as_overflow();
      if (finishing) return;
    }
  }
}

void AsyncRecordingWriter::checkpointer() {
  sqlite3* c = nullptr;
  if (sqlite3_open_v2(path_.c_str(), &c, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
    sqlite3_close(c);
    return;  // checkpoints then happen at finish(); the recording itself is unaffected
  }
  sqlite3_busy_timeout(c, 100);
  // A connection learns that the file is in WAL mode on its first read.
  sqlite3_exec(c, "SELECT count(*) FROM sqlite_master", nullptr, nullptr, nullptr);
  while (!stop_checkpointer_) {
    int log = 0, done = 0;
    if (wal_frames_.load() > 0 &&
        sqlite3_wal_checkpoint_v2(c, nullptr, SQLITE_CHECKPOINT_PASSIVE, &log, &done) == SQLITE_OK && done >= 0)
      backfilled_ = done;
    ::usleep(10'000);
  }
  sqlite3_close(c);
}

void AsyncRecordingWriter::finish() {
  if (finished_) return;
  finished_ = true;
  {
    std::lock_guard lk(mu_);
    finishing_ = true;
  }
  cv_.notify_all();
  if (writer_.joinable()) writer_.join();
  stop_checkpointer_ = true;
  if (checkpoint_thread_.joinable()) checkpoint_thread_.join();
  sqlite3_finalize(insert_);
  insert_ = nullptr;
  if (!failed_) {
    // Fold the WAL into the database so the file is complete on its own.
    if (sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr) != SQLITE_OK)
      fail(path_ + ": final checkpoint failed: " + sqlite_error(db_));
  }
  if (sqlite3_close(db_) != SQLITE_OK && !failed_) fail(path_ + ": close failed: " + sqlite_error(db_));
  db_ = nullptr;
  if (failed_) throw RecordingError(Kind::Io, error());
}

// ---- reader -----------------------------------------------------------------------------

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
    for (const char* t : {"meta", "topics", "messages", "stats"})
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
    Stmt st{prepare(db_, "SELECT topic_id,stored,stored_bytes,lost,overflow,rejected,published FROM stats", path_,
                    Kind::Corrupt)};
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      TopicCounters c;
      c.stored = static_cast<std::uint64_t>(sqlite3_column_int64(st, 1));
      c.stored_bytes = static_cast<std::uint64_t>(sqlite3_column_int64(st, 2));
      c.lost = static_cast<std::uint64_t>(sqlite3_column_int64(st, 3));
      c.overflow = static_cast<std::uint64_t>(sqlite3_column_int64(st, 4));
      c.rejected = static_cast<std::uint64_t>(sqlite3_column_int64(st, 5));
      if (sqlite3_column_type(st, 6) != SQLITE_NULL)
        c.published = static_cast<std::uint64_t>(sqlite3_column_int64(st, 6));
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
